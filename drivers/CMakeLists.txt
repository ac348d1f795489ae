# drivers: real devices behind the HAL. POSIX pieces here; V4L2, CAN and GPIO come later.
marvel_library(marvel_drivers
  SOURCES
    src/monotonic_clock.cpp
    src/file_storage.cpp
    src/fd_console_link.cpp
  PUBLIC_DEPS marvel_hal)
