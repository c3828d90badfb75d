# spa-cli cases of cli_test.sh that need no learner: registered in every build, so the sanitizer
# build (SPA_BUILD_LEARN=OFF) runs the CLI too. `no_learner` checks what such a build refuses.
set(SPA_CLI_TORCH_FREE_CASES
  evaluate_apf evaluate_baselines config_defaults render_apf env_registry
  bad_episodes bad_unknown_key bad_negative_radius bad_missing_file bad_set_key bad_policy bad_flag)
if(NOT SPA_BUILD_LEARN)
  list(APPEND SPA_CLI_TORCH_FREE_CASES no_learner)
elseif(NOT SPA_HAVE_TORCH)
  list(APPEND SPA_CLI_TORCH_FREE_CASES no_torch)
endif()
foreach(case ${SPA_CLI_TORCH_FREE_CASES})
  add_test(NAME cli_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:spa-cli> ${case})
endforeach()

# the torch-free cases of tests/run_paths_test.sh: evaluate/render outputs, infeasible obstacles
foreach(case outputs obstacles)
  add_test(NAME run_paths_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_paths_test.sh $<TARGET_FILE:spa-cli> ${case})
endforeach()

# spa-cli report of a committed sweep summary, and that page in headless chromium (skipped, 77,
# where chromium is missing)
foreach(case summary spread_summary browser)
  add_test(NAME cli_report_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:spa-cli> ${case})
  set_tests_properties(cli_report_${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endforeach()

# docs/config.md against spa-cli config --fields (tests/config_docs_test.sh)
add_test(NAME cli_config_docs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/config_docs_test.sh $<TARGET_FILE:spa-cli> ${PROJECT_SOURCE_DIR})
