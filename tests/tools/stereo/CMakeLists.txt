# tests/tools/stereo: the built marvel-stereo program run as a user would (eval, pair, errors).
marvel_test(test_marvel_stereo
  SOURCES test_marvel_stereo.cpp
  DEPS marvel_imageio marvel_run_program
  LABELS integration)
target_include_directories(test_marvel_stereo PRIVATE "${PROJECT_SOURCE_DIR}/tests/sim")
target_compile_definitions(test_marvel_stereo PRIVATE
  MARVEL_STEREO_EXE="$<TARGET_FILE:marvel-stereo>")
add_dependencies(test_marvel_stereo marvel-stereo)
