# tools/render: marvel-render, the simulated world's data-set renderer (docs/tools/marvel-render.md).
# The library holds everything but the command line, so the tests can use it directly.
marvel_library(marvel_render_tool
  SOURCES
    src/plan_raster.cpp
    src/progress.cpp
    src/render_jobs.cpp
  PUBLIC_DEPS marvel_world marvel_sequence marvel_imageio Threads::Threads)
target_compile_definitions(marvel_render_tool PRIVATE MARVEL_RENDER_VERSION="${PROJECT_VERSION}")

marvel_executable(marvel-render
  SOURCES src/main.cpp
  DEPS marvel_render_tool CLI11::CLI11)
