# --- spa::mpe_spread: MPE2's simple_spread_v3, and its priors (spa::spread_policies) ---
spa_add_test(NAME mpe_spread_test
  SOURCES mpe_spread_config_test.cpp mpe_spread_spec_test.cpp mpe_spread_env_test.cpp
  LIBS spa::mpe_spread)
# the committed MPE2 traces (tests/data/mpe2_spread_trace_n*.json) the equality test replays
target_compile_definitions(mpe_spread_test PRIVATE SPA_TEST_DATA_DIR="${CMAKE_CURRENT_LIST_DIR}/data")
spa_add_test(NAME spread_policies_test SOURCES spread_policies_test.cpp
  LIBS spa::spread_policies spa::mpe_spread)
# a fresh trace recorded from MPE2's sources (SPA_MPE2_DIR, SPA_PETTINGZOO_DIR,
# SPA_GYMNASIUM_DIR) and replayed by mpe_spread_test; skipped (77) where they are not set
add_test(NAME mpe2_spread_trace
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/mpe2_trace_test.sh $<TARGET_FILE:mpe_spread_test>
                 ${CMAKE_CURRENT_LIST_DIR}/..)
set_tests_properties(mpe2_spread_trace PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
