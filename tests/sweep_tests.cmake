# spa-cli sweep tests: one ctest entry per case of sweep_test.sh (tiny budgets, a few seconds
# each), and the sweep submitted to a real single-node Slurm on 127.0.0.1 (slurm_test.sh), which
# reports itself skipped (77) where the cluster cannot be started.
set(SPA_SWEEP_CASES local curriculum restart interrupt failure bad_input emit_slurm marl_eval)
foreach(case ${SPA_SWEEP_CASES})
  add_test(NAME sweep_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:spa-cli> ${case})
  set_tests_properties(sweep_${case} PROPERTIES TIMEOUT 120 LABELS sweep)
endforeach()

add_test(NAME sweep_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:spa-cli>)
# installing Slurm (when missing) and starting the daemons take most of its time
set_tests_properties(sweep_slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS sweep)
