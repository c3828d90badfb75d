# spa-cli smoke and error-path tests, one ctest entry per case of cli_test.sh.
set(SPA_CLI_CASES
  evaluate_apf config_defaults render_apf
  bad_episodes bad_unknown_key bad_negative_radius bad_missing_file bad_set_key bad_policy bad_flag)
foreach(case ${SPA_CLI_CASES})
  add_test(NAME cli_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:spa-cli> ${case})
endforeach()
