# tests/pipeline: end-to-end accuracy of stereo -> vertical edges -> floor data on rendered scenes.
marvel_test(test_pipeline
  SOURCES test_pipeline.cpp
  DEPS marvel_world marvel_core marvel_alloc_guard
  LABELS integration)
marvel_test(bench_pipeline
  SOURCES bench_pipeline.cpp
  DEPS marvel_world marvel_core marvel_fnv1a
  LABELS bench)
