add_library(spa_test_main STATIC test_main.cpp)
target_link_libraries(spa_test_main PUBLIC Catch2::Catch2)

# --- spa::core ---
spa_add_test(NAME core_test
  SOURCES types_test.cpp rng_test.cpp config_io_test.cpp config_fields_test.cpp evaluator_test.cpp vec_env_test.cpp xml_test.cpp event_file_test.cpp
    run_lock_test.cpp run_dir_test.cpp run_paths_test.cpp
  LIBS spa::core spa::flocking spa::apf)

# --- spa::flocking ---
spa_add_test(NAME env_test
  SOURCES flocking_config_test.cpp flocking_spec_test.cpp flocking_layout_test.cpp geometry_test.cpp
    cell_grid_test.cpp
    flocking_env_test.cpp
    flocking_env_in_vec_env_test.cpp
    episode_render_test.cpp episode_raster_test.cpp
  LIBS spa::flocking)

# --- spa::nn: the kernels and layers, torch-free (so the sanitizer build runs them too) ---
spa_add_test(NAME nn_test
  SOURCES cpu_isa_test.cpp small_gemm_test.cpp fast_math_test.cpp parameters_test.cpp layers_test.cpp
    nn_golden_test.cpp
  LIBS spa::nn)

include(${CMAKE_CURRENT_SOURCE_DIR}/mpe_spread_tests.cmake)

# --- spa::apf ---
spa_add_test(NAME apf_test
  SOURCES apf_config_test.cpp apf_policy_test.cpp
  LIBS spa::apf spa::flocking)
# --- the other priors ---
spa_add_test(NAME priors_test SOURCES boids_policy_test.cpp olfati_saber_policy_test.cpp
  LIBS spa::boids spa::olfati_saber spa::flocking)
# --- spa::baselines ---
spa_add_test(NAME baselines_test SOURCES baseline_policies_test.cpp LIBS spa::baselines spa::flocking)
include(${CMAKE_CURRENT_SOURCE_DIR}/plot_tests.cmake)
# --- spa::experiment: the composed config and the policies by name ---
spa_add_test(NAME experiment_test SOURCES experiment_test.cpp best_checkpoint_test.cpp LIBS spa::experiment)

# --- property-based fuzzing of config parsers and env steps ---
spa_add_test(NAME fuzz_test SOURCES fuzz_test.cpp LIBS spa::flocking spa::apf)
if(TARGET spa::learn)
  target_link_libraries(fuzz_test PRIVATE spa::learn)
  target_compile_definitions(fuzz_test PRIVATE SPA_HAVE_LEARN)
endif()

# --- spa-cli without the learners, then spa::learn and the CLI's training ---
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_torch_free_tests.cmake)
# the learners' unit tests check them against LibTorch's autograd, and the CLI's training tests
# export state dicts: they need the torch build
if(SPA_HAVE_TORCH)
  include(${CMAKE_CURRENT_SOURCE_DIR}/learn_tests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/sweep_tests.cmake)
elseif(SPA_BUILD_LEARN)
  # the learners without LibTorch (the sanitizer build): the test files of learn_test that need
  # no torch, so the native learner, its buffer, checkpoints and trainer run under the sanitizers
  # (not learning_test: a learning budget, not a memory check, a minute under ASan; learn_test
  # runs it)
  spa_add_test(NAME learn_native_test
    SOURCES
      learn_config_test.cpp
      algorithm_registry_test.cpp
      ppo_rollout_test.cpp
      replay_buffer_test.cpp
      checkpoint_file_test.cpp
      action_box_test.cpp
      onnx_export_test.cpp
      trainer_state_test.cpp
      trainer_test.cpp
    LIBS spa::learn)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/python_tests.cmake)
