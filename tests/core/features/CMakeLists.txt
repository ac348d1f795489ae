# tests/core/features: 3-D geometry, vertical edges, 360-degree assembly, floor data set.
marvel_test(test_features
  SOURCES
    test_geometry.cpp
    test_line_fit.cpp
    test_vertical_edges.cpp
    test_floor_grid.cpp
    test_view_assembly.cpp
  DEPS marvel_core marvel_alloc_guard
  LABELS unit)
# Rendered robot-turning sequences (the simulator's scenes and renderer).
marvel_test(test_turn_rotation
  SOURCES test_turn_rotation.cpp
  DEPS marvel_world marvel_core marvel_turn_trials
  LABELS integration)
