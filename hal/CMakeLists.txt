# hal: small pure-virtual device interfaces (stereo camera, turntable, odometry, clock,
# storage, console link) and their typed errors.
marvel_library(marvel_hal
  SOURCES
    src/config/range.cpp
    src/error.cpp
    src/turntable_wait.cpp
  PUBLIC_DEPS marvel_core)

# marvel_config: typed, range-checked TOML values, shared by the board-file, scene-file
# and sequence-manifest readers. toml++ comes with it (its header includes toml++).
if(NOT TARGET tomlplusplus::tomlplusplus)
  find_package(tomlplusplus REQUIRED)
endif()
marvel_library(marvel_config
  SOURCES
    src/config/toml_values.cpp
  PUBLIC_DEPS marvel_hal tomlplusplus::tomlplusplus)
