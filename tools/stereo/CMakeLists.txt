# tools/stereo: marvel-stereo, the matcher on one pair (pictures) and the Middlebury evaluation
# against OpenCV StereoBM/StereoSGBM (docs/tools/marvel-stereo.md). OpenCV is linked here only.
find_package(OpenCV REQUIRED COMPONENTS core calib3d imgproc)

marvel_executable(marvel-stereo
  SOURCES
    src/main.cpp
    src/pictures.cpp
    src/evaluate.cpp
  DEPS marvel_core marvel_imageio CLI11::CLI11 opencv_core opencv_calib3d opencv_imgproc)
target_include_directories(marvel-stereo PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_include_directories(marvel-stereo SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
