# tests/firmware: the boot report in-process (unit) and the built `marvel` binary (integration).
marvel_test(test_firmware_report SOURCES test_boot_report.cpp DEPS marvel_firmware LABELS unit)

marvel_test(test_firmware_cli SOURCES test_marvel_cli.cpp DEPS marvel_boards LABELS integration)
target_compile_definitions(test_firmware_cli PRIVATE
  MARVEL_EXE="$<TARGET_FILE:marvel>"
  MARVEL_EXPECTED_VERSION="${PROJECT_VERSION}")
add_dependencies(test_firmware_cli marvel)

# `marvel --acquire` on host-sim over a synthetic recorded sequence (and its typed failures).
marvel_test(test_firmware_acquire
  SOURCES test_acquire.cpp ${PROJECT_SOURCE_DIR}/tests/sim/sequence/synthetic_sequence.cpp
  DEPS marvel_sequence marvel_imageio marvel_run_program
  LABELS integration)
target_include_directories(test_firmware_acquire PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim/sequence)
target_compile_definitions(test_firmware_acquire PRIVATE MARVEL_EXE="$<TARGET_FILE:marvel>")
add_dependencies(test_firmware_acquire marvel)

# The device factory in-process: board keys onto driver configs, errors by board key.
marvel_test(test_firmware_devices
  SOURCES test_devices.cpp ${PROJECT_SOURCE_DIR}/tests/sim/sequence/synthetic_sequence.cpp
  DEPS marvel_firmware LABELS unit)
target_include_directories(test_firmware_devices PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim/sequence)

# The main job: marvel over the recorded thesis tour (rendered by the marvel-render tour test),
# as the README's first command runs it, with the model database in a temporary board copy.
marvel_tour_test(test_main_job NAME "marvel: main job over the recorded tour"
  SOURCES test_main_job.cpp PROGRAMS marvel)

# The main job with the board's acquisition set to a robot turning in place, over a
# robot-turning recording of the corridor that the test renders.
marvel_test(test_turning_job SOURCES test_turning_job.cpp DEPS marvel_run_program
  LABELS integration)
target_compile_definitions(test_turning_job PRIVATE
  MARVEL_EXE="$<TARGET_FILE:marvel>" MARVEL_RENDER_EXE="$<TARGET_FILE:marvel-render>")
add_dependencies(test_turning_job marvel marvel-render)

# The mission's progress check in-process over the recorded tour: visits stopped before their
# floor grid or recognition keep nothing and are played again.
marvel_tour_test(test_mission_abort NAME "marvel: a stopped visit keeps nothing"
  SOURCES test_mission_abort.cpp DEPS marvel_firmware)

# The operator console in-process: line assembly, dispatch, replies, congestion.
marvel_test(test_firmware_console SOURCES test_console.cpp DEPS marvel_firmware LABELS unit)

# `marvel --console` over stdio on the recorded tour, as an operator types the commands.
marvel_tour_test(test_console_job NAME "marvel: console over the recorded tour"
  SOURCES test_console_job.cpp PROGRAMS marvel)
