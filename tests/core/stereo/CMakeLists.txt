# Stereo tests (thesis Ch. 3): edges, disparity-space planes, the matcher, Middlebury; benchmark.
marvel_test(test_stereo
  SOURCES
    test_edges.cpp
    test_disparity_space.cpp
    test_matcher.cpp
  DEPS marvel_core marvel_alloc_guard marvel_imageio)
marvel_test(bench_edges SOURCES bench_edges.cpp DEPS marvel_core marvel_imageio LABELS bench)

# The benchmark renders the simulated rooms and runs OpenCV's StereoBM and StereoSGBM on the same
# pairs as the reference (a benchmark-only dependency, as in tools/stereo).
find_package(OpenCV REQUIRED COMPONENTS core calib3d imgproc)
# Middlebury against StereoSGBM at the same pixels (OpenCV is the reference, test-only).
marvel_test(test_middlebury
  SOURCES test_middlebury.cpp
  DEPS marvel_core marvel_imageio opencv_core opencv_calib3d opencv_imgproc
  LABELS integration)
target_include_directories(test_middlebury PRIVATE "${PROJECT_SOURCE_DIR}/tools/stereo/src")
target_include_directories(test_middlebury SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
marvel_executable(bench_stereo
  SOURCES bench_stereo.cpp
  DEPS marvel_core marvel_imageio marvel_world marvel_fnv1a opencv_core opencv_calib3d
    opencv_imgproc)
target_include_directories(bench_stereo PRIVATE "${PROJECT_SOURCE_DIR}/tools/stereo/src")
target_include_directories(bench_stereo SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(bench_stereo PRIVATE
  MARVEL_SHARED_DATA_DIR="${MARVEL_SHARED_DATA_DIR}"
  MARVEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME "bench_stereo (stereo): rendered 288x227 and 640x480 pairs, Middlebury, one quick pass"
  COMMAND bench_stereo --quick)
set_tests_properties("bench_stereo (stereo): rendered 288x227 and 640x480 pairs, Middlebury, one quick pass"
  PROPERTIES LABELS bench)
