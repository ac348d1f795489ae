# firmware: the `marvel` executable. marvel_firmware holds everything but main() so that tests
# can call the boot report and the command line in-process.
marvel_library(marvel_firmware
  SOURCES
    src/boot_report.cpp
    src/core_arenas.cpp
    src/firmware_cli.cpp
    src/rig_figures.cpp
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/src"
  PUBLIC_DEPS marvel_boards
  PRIVATE_DEPS CLI11::CLI11)
target_compile_definitions(marvel_firmware PUBLIC MARVEL_VERSION="${PROJECT_VERSION}")

marvel_executable(marvel SOURCES src/main.cpp DEPS marvel_firmware)
set_target_properties(marvel PROPERTIES OUTPUT_NAME marvel)
