# tools/deploy/package.cmake: the CPack configuration of the Debian packages (docs/deploy.md).
# `cpack -G DEB` in a release build directory makes marvel_<version>_<arch>.deb (component
# firmware) and marvel-tools_<version>_<arch>.deb (component tools), for the architecture of the
# machine that built them: dpkg --print-architecture.
set(MARVEL_PACKAGE_MAINTAINER "MARVEL firmware team" CACHE STRING
    "Maintainer field of the Debian packages (Debian wants \"Name <address>\")")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME marvel)
set(CPACK_PACKAGE_VENDOR "MARVEL firmware team")
set(CPACK_PACKAGE_CONTACT "${MARVEL_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
# The first line of both packages' Description (CPack puts it above each component's text).
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "MARVEL: a mobile robot recognises rooms from stereo vision")
# Installed as with `cmake --install --prefix /usr`, into CPack's staging DESTDIR, so the paths
# the install writes into the systemd unit are those of the installed package.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_THREADS 1)

set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL firmware tools)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${MARVEL_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_FIRMWARE_PACKAGE_NAME marvel)
set(CPACK_DEBIAN_FIRMWARE_DESCRIPTION
   "The robot firmware and its systemd service.
MARVEL (Braunegg, MIT 1990) recognises which room a mobile robot is in, and where
it stands in it, from stereo vision against room models it builds and updates
itself. This package holds the firmware (marvel), the operator's console client
(marvel-console), the shipped board files (can-robot, can-robot-turning,
gpio-robot, host-sim), a systemd service that serves the console of the board in
/etc/marvel/board as the system user marvel, with models kept in
/var/lib/marvel, and a udev rule that gives /dev/gpiochip* to group gpio.")
set(CPACK_DEBIAN_FIRMWARE_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_FIRMWARE_PACKAGE_RECOMMENDS "systemd")
set(CPACK_DEBIAN_FIRMWARE_PACKAGE_SUGGESTS "marvel-tools, can-utils, v4l-utils")
set(CPACK_DEBIAN_FIRMWARE_PACKAGE_CONTROL_EXTRA
    "${CMAKE_CURRENT_LIST_DIR}/debian/postinst"
    "${CMAKE_CURRENT_LIST_DIR}/debian/prerm"
    "${CMAKE_CURRENT_LIST_DIR}/debian/postrm")

set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME marvel-tools)
set(CPACK_DEBIAN_TOOLS_PACKAGE_SECTION science)
set(CPACK_DEBIAN_TOOLS_DESCRIPTION
   "Bench and lab tools: stereo check, simulated world, evaluation.
marvel-stereo shows a stereo pair's matched edges (to check a robot's rig from
the images of marvel --acquire) and scores the matcher on Middlebury pairs;
marvel-render renders the simulated rooms (scenes in /usr/share/marvel/scenes)
into recorded sequences the host-sim board replays; marvel-eval runs the
thesis' Chapter 8 evaluation.")

# The runtime libraries: found by dpkg-shlibdeps (package dpkg-dev) from what the programs
# link. Without it, the libraries a Debian 12 build links, named by hand.
find_program(MARVEL_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(MARVEL_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  message(STATUS "dpkg-shlibdeps not found: the Debian packages name Debian 12's libraries")
  string(APPEND CPACK_DEBIAN_FIRMWARE_PACKAGE_DEPENDS
         ", libc6 (>= 2.36), libstdc++6 (>= 12), libgcc-s1, libgpiod2 (>= 1.6),"
         " libtomlplusplus3, libpng16-16, zlib1g")
  set(CPACK_DEBIAN_TOOLS_PACKAGE_DEPENDS
      "libc6 (>= 2.36), libstdc++6 (>= 12), libgcc-s1, libtomlplusplus3, libpng16-16, zlib1g,"
      " libopencv-core406, libopencv-imgproc406, libopencv-calib3d406")
endif()

include(CPack)
cpack_add_component(firmware DISPLAY_NAME "MARVEL firmware"
  DESCRIPTION "marvel, marvel-console, boards, systemd unit")
cpack_add_component(tools DISPLAY_NAME "MARVEL tools"
  DESCRIPTION "marvel-stereo, marvel-render, marvel-eval")
