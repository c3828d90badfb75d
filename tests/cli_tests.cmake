# spa-cli cases that train (cli_test.sh, reliability_test.sh, export_test.sh); the torch-free
# ones are in cli_torch_free_tests.cmake.
set(SPA_CLI_CASES
  priors more_agents neighbours_budget set_network plot mpe_spread_train resume_flags
  pack_train matd3_resume train_maddpg train_spa-marl train_spa-marl-actor train_spa-marl-critic
  train_naive-spa train_matd3 train_spa-matd3 train_bc train_mappo train_ippo ppo torch_backend attention)
foreach(case ${SPA_CLI_CASES})
  add_test(NAME cli_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:spa-cli> ${case})
endforeach()

# the same bytes on every build of the kernels (SPA_ISA); a build the CPU lacks is skipped (77)
foreach(case isa_avx2 isa_avx512 isa_refusal)
  add_test(NAME cli_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:spa-cli> ${case})
  set_tests_properties(cli_${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()

# reliability of training: signals, SIGKILL + resume, hostile input (tests/reliability_test.sh)
set(SPA_RELIABILITY_CASES
  sigint sigterm sigkill_resume sigkill_resume_pack concurrent_run existing_run_dir corrupted_checkpoint mismatched_checkpoint
  stale_temporaries hostile_input
  disk_full_checkpoint disk_full_csv read_only)
foreach(case ${SPA_RELIABILITY_CASES})
  add_test(NAME reliability_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reliability_test.sh $<TARGET_FILE:spa-cli> ${case})
  # the disk cases skip (77) where no tmpfs can be mounted
  set_tests_properties(reliability_${case} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

# spa-cli export (tests/export_test.sh): `actor` loads the exported actors with Python's torch
# and reports itself skipped (77) where no Python imports torch
foreach(case actor errors)
  add_test(NAME cli_export_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/export_test.sh $<TARGET_FILE:spa-cli>
                   ${PROJECT_BINARY_DIR}/python ${case})
  set_tests_properties(cli_export_${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()

# hostile run names and paths, --force on what is not a run (tests/run_paths_test.sh)
foreach(case names force sweep export_out)
  add_test(NAME run_paths_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_paths_test.sh $<TARGET_FILE:spa-cli> ${case})
  set_tests_properties(run_paths_${case} PROPERTIES TIMEOUT 300)
endforeach()

# spa-cli report of a tiny sweep (tests/report_test.sh; the torch-free cases are in
# cli_torch_free_tests.cmake)
add_test(NAME cli_report_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:spa-cli> sweep)
set_tests_properties(cli_report_sweep PROPERTIES TIMEOUT 300)

# docs/cli.md against every subcommand's --help (tests/cli_docs_test.sh): a flag added to one
# and not the other fails here
add_test(NAME cli_docs_match_help
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_docs_test.sh $<TARGET_FILE:spa-cli>
                 ${PROJECT_SOURCE_DIR}/docs/cli.md)

# cmake --install, the CMake package and examples/custom_env built against it (tests/install_test.sh)
foreach(case layout unwritable example algorithm)
  add_test(NAME install_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${case})
  set_tests_properties(install_${case} PROPERTIES TIMEOUT 600)
endforeach()

# spa-cli export of every env's and network's actors as ONNX (checked by onnx.checker, run by ONNX
# Runtime) and torch.load files (and to_torch()), against our actor (tests/onnx_export_test.sh);
# skipped (77) where python3-onnx, python3-torch or onnxruntime-node are missing (scripts/setup.sh
# --tests installs them)
foreach(case flocking_mlp flocking_set flocking_attention mpe_spread_mlp mpe_spread_set mpe_spread_attention
             mpe_spread_mappo errors)
  add_test(NAME cli_export_onnx_${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/onnx_export_test.sh $<TARGET_FILE:spa-cli>
                   ${PROJECT_BINARY_DIR}/python ${case})
  set_tests_properties(cli_export_onnx_${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()

# the Debian package CPack makes from this build (tests/deb_test.sh)
add_test(NAME package_deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(package_deb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# TensorBoard's own loader reads a run's event files, equal to its CSVs (tests/tensorboard_test.sh);
# skipped (77) without a tensorflow/tensorboard tree, protoc, python3-protobuf or python3-absl
add_test(NAME cli_tensorboard COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tensorboard_test.sh $<TARGET_FILE:spa-cli>)
set_tests_properties(cli_tensorboard PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
