# tests/firmware: the boot report in-process (unit) and the built `marvel` binary (integration).
marvel_test(test_firmware_report SOURCES test_boot_report.cpp DEPS marvel_firmware LABELS unit)

marvel_test(test_firmware_cli SOURCES test_marvel_cli.cpp DEPS marvel_boards LABELS integration)
target_compile_definitions(test_firmware_cli PRIVATE
  MARVEL_EXE="$<TARGET_FILE:marvel>"
  MARVEL_EXPECTED_VERSION="${PROJECT_VERSION}")
add_dependencies(test_firmware_cli marvel)
