# tools/deploy: what `cmake --install` puts on a robot's computer (docs/deploy.md), in two
# components that CPack makes into two Debian packages (package.cmake):
#   firmware -> package marvel: marvel, marvel-console, the robot and host-sim boards, the
#               operator's docs, the systemd unit, the GPIO udev rule, the maintainer scripts;
#   tools    -> package marvel-tools: marvel-stereo (a camera pair's matched edges, to check a
#               rig), marvel-render and marvel-eval with the scene files (bench and lab machines;
#               marvel-stereo pulls in OpenCV, which the firmware does not need).
# Not installed: tests, benchmarks, HIL bench programs (marvel-guarded, marvel-isotp-client,
# marvel-sim-can-nodes), marvel_world_demo, the hil-bench-* boards (vivid, vcan0 and gpio-sim
# lines of the bench VM, no robot's hardware).
include(GNUInstallDirs)

set(MARVEL_SYSTEMD_UNITDIR "lib/systemd/system" CACHE STRING
    "Where the systemd unit is installed (relative to the install prefix, or absolute)")
set(MARVEL_UDEV_RULESDIR "lib/udev/rules.d" CACHE STRING
    "Where the udev rule is installed (relative to the install prefix, or absolute)")

install(TARGETS marvel marvel-console
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT firmware)
install(TARGETS marvel-stereo marvel-render marvel-eval
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT tools)

# Boards, read-only under share/marvel/boards/<name>/board.toml. The robot boards keep their
# models in /var/lib/marvel (the unit's StateDirectory); the operator copies one to
# /etc/marvel/board. host-sim resolves its storage and tour against the board directory
# (../../var/...), i.e. share/marvel/var/: fine for `--report`, copy it to run the tour.
foreach(board host-sim can-robot can-robot-turning gpio-robot)
  install(FILES "${PROJECT_SOURCE_DIR}/boards/${board}/board.toml"
    DESTINATION "${CMAKE_INSTALL_DATADIR}/marvel/boards/${board}" COMPONENT firmware)
endforeach()

# The operator's documents: installing, configuring, watching, the console, the board keys and
# the device drivers' faults.
install(FILES
    "${PROJECT_SOURCE_DIR}/docs/deploy.md"
    "${PROJECT_SOURCE_DIR}/docs/console.md"
    "${PROJECT_SOURCE_DIR}/docs/boards.md"
    "${PROJECT_SOURCE_DIR}/docs/drivers-v4l2.md"
    "${PROJECT_SOURCE_DIR}/docs/drivers-can-gpio.md"
    "${PROJECT_SOURCE_DIR}/docs/model-database-format.md"
  DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT firmware)

install(FILES
    "${PROJECT_SOURCE_DIR}/sim/scenes/corridor9.toml"
    "${PROJECT_SOURCE_DIR}/sim/scenes/room913.toml"
    "${PROJECT_SOURCE_DIR}/sim/scenes/room914.toml"
    "${PROJECT_SOURCE_DIR}/sim/scenes/room915.toml"
    "${PROJECT_SOURCE_DIR}/sim/scenes/room9pr.toml"
  DESTINATION "${CMAKE_INSTALL_DATADIR}/marvel/scenes" COMPONENT tools)
install(FILES
    "${PROJECT_SOURCE_DIR}/docs/tools/marvel-stereo.md"
    "${PROJECT_SOURCE_DIR}/docs/tools/marvel-render.md"
    "${PROJECT_SOURCE_DIR}/docs/eval-protocol.md"
  DESTINATION "${CMAKE_INSTALL_DATAROOTDIR}/doc/marvel-tools" COMPONENT tools)

# The unit names the installed program, so its paths are written when installing, for the
# prefix of that install (CPack installs with prefix /usr into its staging DESTDIR).
install(CODE "
  set(marvel_bindir \"${CMAKE_INSTALL_BINDIR}\")
  set(marvel_docdir \"${CMAKE_INSTALL_DOCDIR}\")
  foreach(dir marvel_bindir marvel_docdir)
    if(NOT IS_ABSOLUTE \"\${\${dir}}\")
      set(\${dir} \"\${CMAKE_INSTALL_PREFIX}/\${\${dir}}\")
    endif()
  endforeach()
  file(READ \"${CMAKE_CURRENT_SOURCE_DIR}/marvel.service\" unit)
  string(REPLACE \"ExecStart=/usr/bin/marvel \" \"ExecStart=\${marvel_bindir}/marvel \"
         unit \"\${unit}\")
  string(REPLACE \"Documentation=file:/usr/share/doc/marvel/\"
         \"Documentation=file:\${marvel_docdir}/\" unit \"\${unit}\")
  file(WRITE \"${CMAKE_CURRENT_BINARY_DIR}/unit/marvel.service\" \"\${unit}\")
" COMPONENT firmware)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/unit/marvel.service"
  DESTINATION "${MARVEL_SYSTEMD_UNITDIR}" COMPONENT firmware)
install(FILES 60-marvel-gpio.rules DESTINATION "${MARVEL_UDEV_RULESDIR}" COMPONENT firmware)

include(package.cmake)
