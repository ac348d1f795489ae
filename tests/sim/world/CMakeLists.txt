# tests/sim/world: scene loading, the stereo renderer's geometry and ground truth, and the
# render benchmark (label bench).
marvel_test(test_sim_world
  SOURCES
    test_scene.cpp
    test_render.cpp
  DEPS marvel_world)

marvel_executable(bench_render
  SOURCES bench_render.cpp
  DEPS marvel_world)
add_test(NAME "bench_render (world): one 8-view visit of Room 914"
  COMMAND bench_render --runs 1 ${PROJECT_SOURCE_DIR}/sim/scenes/room914.toml)
set_tests_properties("bench_render (world): one 8-view visit of Room 914" PROPERTIES LABELS bench)
