# tests/core/pipeline: the images-to-data-set chain on rendered views.
marvel_test(test_core_pipeline
  SOURCES test_data_set_builder.cpp
  DEPS marvel_world marvel_core marvel_alloc_guard marvel_turn_trials
  LABELS unit)
