# tests/tools/eval: marvel-eval's library (laser logs to data sets) and the tool.
marvel_test(test_eval_laser
  SOURCES test_laser.cpp
  DEPS marvel_eval_lib ZLIB::ZLIB
  LABELS unit)

# The Ch. 8 protocol on the simulated tour: its pure pieces (unit) and, as a hidden case, the
# whole protocol over the tour rendered into the build tree (integration).
marvel_test(test_eval_sim_protocol
  SOURCES test_sim_protocol.cpp
  DEPS marvel_eval_lib marvel_sequence marvel_run_program
  LABELS unit)
target_compile_definitions(test_eval_sim_protocol PRIVATE
  MARVEL_RENDER_EXE="$<TARGET_FILE:marvel-render>")
add_dependencies(test_eval_sim_protocol marvel-render)
add_test(NAME "marvel-eval: thesis protocol on the simulated tour"
  COMMAND test_eval_sim_protocol "[.protocol]")
set_tests_properties("marvel-eval: thesis protocol on the simulated tour" PROPERTIES
  LABELS integration TIMEOUT 900 SKIP_RETURN_CODE 77 FIXTURES_REQUIRED marvel_tour)

# The online loop over one real laser log, scored (hidden case "[.laser-run]", integration).
add_test(NAME "marvel-eval: laser loop over aces, scored"
  COMMAND test_eval_laser "[.laser-run]")
set_tests_properties("marvel-eval: laser loop over aces, scored" PROPERTIES
  LABELS integration TIMEOUT 300 SKIP_RETURN_CODE 77)
# The goals (no false positive, 80 % recall, median pose error) on each of the four logs.
add_test(NAME "marvel-eval: laser loop over the four logs, goals"
  COMMAND test_eval_laser "[.laser-all]")
set_tests_properties("marvel-eval: laser loop over the four logs, goals" PROPERTIES
  LABELS integration TIMEOUT 600 SKIP_RETURN_CODE 77)

# The report opened in headless Chromium (hidden case "[.browser]", integration): a quick
# `marvel-eval all` over the rendered tour and one laser log, the DOM and a screenshot checked.
# Skipped (77) when Chromium is not installed.
marvel_test(test_eval_report_browser
  SOURCES test_report_browser.cpp
  DEPS marvel_imageio marvel_run_program
  LABELS integration)
target_compile_definitions(test_eval_report_browser PRIVATE
  MARVEL_EVAL_EXE="$<TARGET_FILE:marvel-eval>")
add_dependencies(test_eval_report_browser marvel-eval)
add_test(NAME "marvel-eval: the report in headless Chromium"
  COMMAND test_eval_report_browser "[.browser]")
set_tests_properties("marvel-eval: the report in headless Chromium" PROPERTIES
  LABELS integration TIMEOUT 600 SKIP_RETURN_CODE 77 FIXTURES_REQUIRED marvel_tour)
