# tests/hil: the hardware-in-the-loop bench in a virtual machine (label hil). Debian's kernel
# boots under qemu with vivid, vcan and gpio-sim; the bench program plays the world inside it.
# Without qemu or the kernel packages the tests exit 77 (skipped) and say why.

# marvel-guarded: the firmware with the allocation guard armed over its acquisition loop (the
# bench runs it instead of marvel); the same guard over the loop on the host, with the real
# drivers on fake video nodes, simulated CAN nodes and scripted GPIO lines.
marvel_library(marvel_hil_loop_guard
  SOURCES guarded/loop_guard.cpp
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/guarded"
  PUBLIC_DEPS marvel_firmware marvel_alloc_guard)
marvel_executable(marvel-guarded SOURCES guarded/main.cpp DEPS marvel_hil_loop_guard)
if(TARGET marvel_sim_devices)
  marvel_test(test_guarded_loop
    SOURCES guarded/test_guarded_loop.cpp ${PROJECT_SOURCE_DIR}/tests/drivers/v4l2/fake_v4l2.cpp
    DEPS marvel_hil_loop_guard marvel_sim_devices marvel_sim
    LABELS integration)
  target_include_directories(test_guarded_loop PRIVATE ${PROJECT_SOURCE_DIR}/tests/drivers/v4l2)
endif()

pkg_check_modules(MARVEL_HIL_GPIOD IMPORTED_TARGET libgpiod)
if(NOT MARVEL_HIL_GPIOD_FOUND)
  message(STATUS "hil: libgpiod not found, the HIL bench is not built")
  return()
endif()

add_executable(marvel-hil-bench
  bench/main.cpp
  bench/selftest.cpp
  bench/world.cpp
  bench/firmware_process.cpp
  bench/v4l2_stream.cpp
  bench/loopback_camera.cpp
  bench/gpio_sim.cpp)
target_link_libraries(marvel-hil-bench PRIVATE
  marvel_sim_devices marvel_drivers marvel_boards marvel_sequence marvel_imageio
  PkgConfig::MARVEL_HIL_GPIOD Threads::Threads)
marvel_target_defaults(marvel-hil-bench)

set(MARVEL_HIL_ASSETS "${PROJECT_BINARY_DIR}/hil-assets")
set(MARVEL_HIL_TOOLS "${PROJECT_SOURCE_DIR}/tools/hil")

# Kernel, modules (gpio-sim built out of tree) and the base initramfs, cached in the build tree.
add_test(NAME "hil: prepare VM assets"
  COMMAND bash "${MARVEL_HIL_TOOLS}/prepare-assets.sh" "${MARVEL_HIL_ASSETS}")
set_tests_properties("hil: prepare VM assets" PROPERTIES
  LABELS hil FIXTURES_SETUP hil_assets SKIP_RETURN_CODE 77 TIMEOUT 900)

# The world the acquisition tests show: one rendered 8-view visit of Room 914 (thesis rig).
set(MARVEL_HIL_SEQUENCE "${PROJECT_BINARY_DIR}/hil-sequence")
add_test(NAME "hil: render the bench sequence"
  COMMAND marvel-render visit "${PROJECT_SOURCE_DIR}/sim/scenes/room914.toml" --visit 1
          --out "${MARVEL_HIL_SEQUENCE}" --format pgm --no-truth --force)
set_tests_properties("hil: render the bench sequence" PROPERTIES
  LABELS hil FIXTURES_SETUP hil_sequence TIMEOUT 300)

# marvel_hil_vm_test(<name> SCRIPT <in-VM script> [BINS ...] [FILES src=dest ...]
#                    [ENV NAME=VALUE ...] [FIXTURES ...] [TIMEOUT s])
# One VM boot running SCRIPT with the programs BINS in its PATH.
function(marvel_hil_vm_test name)
  cmake_parse_arguments(ARG "" "SCRIPT;TIMEOUT" "BINS;FILES;ENV;FIXTURES" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(command bash "${MARVEL_HIL_TOOLS}/run-vm.sh"
    --assets "${MARVEL_HIL_ASSETS}"
    --work "${CMAKE_CURRENT_BINARY_DIR}/vm/${name}"
    --test "${CMAKE_CURRENT_SOURCE_DIR}/vm/${ARG_SCRIPT}"
    --timeout ${ARG_TIMEOUT})
  foreach(bin IN LISTS ARG_BINS)
    list(APPEND command --bin "$<TARGET_FILE:${bin}>")
  endforeach()
  foreach(file IN LISTS ARG_FILES)
    list(APPEND command --file "${file}")
  endforeach()
  foreach(env IN LISTS ARG_ENV)
    list(APPEND command --env "${env}")
  endforeach()
  add_test(NAME "hil: ${name}" COMMAND ${command})
  # Boot and shutdown on top of the test's own limit; run-vm.sh kills qemu before this.
  # One VM at a time, and it counts as two processors: the emulated machine's frame, CAN and
  # step timing is real time: with the host's cores busy, the bench's cameras were starved of
  # frames (a capture timeout in acquire-can).
  math(EXPR ctest_timeout "${ARG_TIMEOUT} + 150")
  set_tests_properties("hil: ${name}" PROPERTIES
    LABELS hil FIXTURES_REQUIRED "hil_assets;${ARG_FIXTURES}" SKIP_RETURN_CODE 77
    TIMEOUT ${ctest_timeout}
    RESOURCE_LOCK hil_vm
    PROCESSORS 2)
endfunction()

marvel_hil_vm_test(kernel-drivers SCRIPT selftest.sh BINS marvel-hil-bench TIMEOUT 120)

# marvel_hil_acquire_test(<name> BOARD <board> [FAULT f] [EXPECT text] [GUARD text] [TIMEOUT s])
# `marvel-guarded --acquire` (the firmware with the allocation guard over its acquisition loop)
# through the kernel drivers while the bench plays the world. GUARD: the guard's line the
# firmware must print (default: no allocation in all 8 views).
set(MARVEL_HIL_GUARD_CLEAN "allocation guard: 0 allocations in the acquisition loop (")
function(marvel_hil_acquire_test name)
  cmake_parse_arguments(ARG "" "BOARD;FAULT;EXPECT;GUARD;TIMEOUT" "" ${ARGN})
  if(NOT ARG_FAULT)
    set(ARG_FAULT none)
  endif()
  if(NOT ARG_GUARD)
    set(ARG_GUARD "${MARVEL_HIL_GUARD_CLEAN}8 views)")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 240)
  endif()
  math(EXPR firmware_timeout "${ARG_TIMEOUT} - 30")
  marvel_hil_vm_test(${name} SCRIPT acquire.sh TIMEOUT ${ARG_TIMEOUT}
    BINS marvel-hil-bench marvel-guarded
    FILES "${PROJECT_SOURCE_DIR}/boards=/hil/boards" "${MARVEL_HIL_SEQUENCE}=/hil/sequence"
    ENV "HIL_BOARD=${ARG_BOARD}" "HIL_FAULT=${ARG_FAULT}" "HIL_EXPECT=${ARG_EXPECT}"
        "HIL_GUARD=${ARG_GUARD}" "HIL_FIRMWARE=marvel-guarded"
        "HIL_FW_TIMEOUT=${firmware_timeout}"
    FIXTURES hil_sequence)
endfunction()

marvel_hil_acquire_test(acquire-can BOARD hil-bench-can)
marvel_hil_acquire_test(acquire-gpio BOARD hil-bench-gpio)

# Faults: each ends in its typed error (or, for transient ones, counters) within its timeout.
# EXPECT lists the firmware's error line, alternatives separated by '|'. Where the fault stops
# the acquisition inside the loop, the guard covered the views before it.
marvel_hil_acquire_test(fault-camera-stops BOARD hil-bench-can FAULT camera-stops
  EXPECT "capture: fault" GUARD "${MARVEL_HIL_GUARD_CLEAN}")
marvel_hil_acquire_test(fault-camera-errors BOARD hil-bench-can FAULT camera-errors)
marvel_hil_acquire_test(fault-can-bus-off BOARD hil-bench-can FAULT can-bus-off
  EXPECT "move: fault (CAN bus bus-off" GUARD "${MARVEL_HIL_GUARD_CLEAN}")
marvel_hil_acquire_test(fault-drive-never-homes BOARD hil-bench-can FAULT drive-never-homes
  EXPECT "home: timeout" GUARD "allocation guard: the acquisition loop did not run")
marvel_hil_acquire_test(fault-home-never-triggers BOARD hil-bench-gpio FAULT home-never-triggers
  EXPECT "home: timeout|home: fault" GUARD "allocation guard: the acquisition loop did not run")

# The CAN console against the kernel's own ISO-TP: marvel --console on a board whose console
# is ISO-TP on vcan0, driven by marvel-isotp-client on a can-isotp socket (docs/hil-bench.md,
# "The CAN console against the kernel's ISO-TP").
add_executable(marvel-isotp-client isotp_client.cpp)
marvel_target_defaults(marvel-isotp-client)
marvel_hil_vm_test(console-can SCRIPT console-can.sh TIMEOUT 180
  BINS marvel marvel-isotp-client marvel-console
  FILES "${PROJECT_SOURCE_DIR}/boards=/hil/boards" "${MARVEL_HIL_SEQUENCE}=/hil/sequence"
  FIXTURES hil_sequence)

# The whole mission on a live visit through the console: marvel --console --fresh on a copy of
# the bench board (storage made writable) runs a visit acquired by the kernel drivers through
# stereo, recognition, a new model and the save, while the bench plays the world
# (docs/hil-bench.md, "The live mission through the console").
foreach(variant can gpio)
  marvel_hil_vm_test(mission-${variant} SCRIPT mission.sh TIMEOUT 240
    BINS marvel-hil-bench marvel
    FILES "${PROJECT_SOURCE_DIR}/boards=/hil/boards" "${MARVEL_HIL_SEQUENCE}=/hil/sequence"
    ENV "HIL_BOARD=hil-bench-${variant}" "HIL_FW_TIMEOUT=210"
    FIXTURES hil_sequence)
endforeach()

# A camera that stops during the live visit: the console's run ends in an err line naming the
# visit and the capture fault, and the console goes on (status answers, quit ends it, exit 0).
marvel_hil_vm_test(mission-camera-stops SCRIPT mission.sh TIMEOUT 240
  BINS marvel-hil-bench marvel
  FILES "${PROJECT_SOURCE_DIR}/boards=/hil/boards" "${MARVEL_HIL_SEQUENCE}=/hil/sequence"
  ENV "HIL_BOARD=hil-bench-can" "HIL_FW_TIMEOUT=210" "HIL_FAULT=camera-stops"
      "HIL_COMMANDS=run\\nstatus\\nquit\\n"
      "HIL_EXPECTS=err run: visit live-1 failed: #capture: fault#  places 0, #ok bye"
  FIXTURES hil_sequence)

# The operator's Ctrl-C during the live visit: marvel --console on the CAN bench board with its
# console as ISO-TP on vcan0 (the drives' bus), driven by marvel-console from a fifo; `progress`
# finds a move under way, `abort` stops it: the run's err line, the drive's emergency stop on the
# wire (marvel-hil-mks-watch), nothing saved, status counts the abort, and the next run makes a
# visit and the save (docs/hil-bench.md, "The operator's abort during a live visit").
add_executable(marvel-hil-mks-watch mks_watch.cpp)
marvel_target_defaults(marvel-hil-mks-watch)
marvel_hil_vm_test(mission-abort SCRIPT mission-abort.sh TIMEOUT 240
  BINS marvel-hil-bench marvel marvel-console marvel-hil-mks-watch
  FILES "${PROJECT_SOURCE_DIR}/boards=/hil/boards" "${MARVEL_HIL_SEQUENCE}=/hil/sequence"
  ENV "HIL_FW_TIMEOUT=210"
  FIXTURES hil_sequence)
