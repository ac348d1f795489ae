# tests/deploy: the install rules, the systemd unit and the Debian packages (tools/deploy,
# docs/deploy.md), from the built tree: install into a scratch root, run the installed firmware,
# verify the unit, build the .debs with CPack and read them back (about 10 s).
add_test(NAME "deploy: install tree, systemd unit and Debian packages"
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/test_deploy.sh" "${PROJECT_BINARY_DIR}"
          "${CMAKE_COMMAND}" "${CMAKE_CPACK_COMMAND}")
set_tests_properties("deploy: install tree, systemd unit and Debian packages" PROPERTIES
  LABELS integration TIMEOUT 300)
