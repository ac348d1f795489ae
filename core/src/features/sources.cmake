# Sources of the geometry/features/grid modules (thesis 2.3, Ch. 4), added to marvel_core.
set(MARVEL_CORE_FEATURES_SOURCES
  floor_grid.cpp
  geometry.cpp
  line_fit.cpp
  turn_loop_closure.cpp
  turn_view.cpp
  vertical_edges.cpp
  view_assembly.cpp
  workspace.cpp)
