# tools/eval: marvel-eval, the evaluation of thesis Ch. 8 (HTML report); its library is tested.
find_package(ZLIB REQUIRED)

marvel_library(marvel_eval_lib
  SOURCES
    src/carmen_log.cpp
    src/laser_data_sets.cpp
    src/laser_eval.cpp
    src/laser_report.cpp
    src/report.cpp
    src/sim_protocol.cpp
    src/sim_report.cpp
    src/summary_report.cpp
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/src"
  PUBLIC_DEPS marvel_core marvel_hal
  PRIVATE_DEPS ZLIB::ZLIB marvel_sequence marvel_imageio marvel_world)

marvel_executable(marvel-eval
  SOURCES src/main.cpp
  DEPS marvel_eval_lib CLI11::CLI11)
