# sim/world: scene files (TOML) and the stereo turntable renderer of the simulated world.
if(NOT TARGET tomlplusplus::tomlplusplus)
  find_package(tomlplusplus REQUIRED)
endif()

marvel_library(marvel_world
  SOURCES
    src/acquisition.cpp
    src/plan.cpp
    src/render.cpp
    src/scene_load.cpp
    src/scene_state.cpp
    src/texture.cpp
  PUBLIC_DEPS marvel_core marvel_imageio
  PRIVATE_DEPS marvel_config)

# Example program: renders a visit of a scene and writes PNG pictures and an SVG plan.
marvel_executable(marvel_world_demo
  SOURCES src/marvel_world_demo.cpp
  DEPS marvel_world marvel_imageio)
