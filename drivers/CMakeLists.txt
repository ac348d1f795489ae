# drivers: real devices behind the HAL: POSIX pieces, CAN buses and drives, GPIO step/dir, V4L2.
include(src/can/sources.cmake)
include(src/gpio/sources.cmake)
include(src/v4l2/sources.cmake)
list(TRANSFORM MARVEL_DRIVERS_CAN_SOURCES PREPEND src/can/)
list(TRANSFORM MARVEL_DRIVERS_GPIO_SOURCES PREPEND src/gpio/)
list(TRANSFORM MARVEL_DRIVERS_V4L2_SOURCES PREPEND src/v4l2/)

marvel_library(marvel_drivers
  SOURCES
    src/monotonic_clock.cpp
    src/file_storage.cpp
    src/fd_console_link.cpp
    src/service_notifier.cpp
    ${MARVEL_DRIVERS_CAN_SOURCES}
    ${MARVEL_DRIVERS_GPIO_SOURCES}
    ${MARVEL_DRIVERS_V4L2_SOURCES}
  PUBLIC_DEPS marvel_hal)
# Libraries the GPIO and V4L2 drivers link (added by their sources.cmake, if any).
if(MARVEL_DRIVERS_LINK_LIBRARIES)
  target_link_libraries(marvel_drivers PUBLIC ${MARVEL_DRIVERS_LINK_LIBRARIES})
endif()
