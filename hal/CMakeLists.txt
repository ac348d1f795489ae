# hal: small pure-virtual device interfaces (stereo camera, turntable, odometry, clock,
# storage, console link) and their typed errors.
marvel_library(marvel_hal
  SOURCES
    src/error.cpp
    src/turntable_wait.cpp
  PUBLIC_DEPS marvel_core)
