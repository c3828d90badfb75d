# spa::learn tests: one file per source file of libspa/learn, plus mlp_test (libspa/nn's networks
# against torch) and reference_update.cpp (the autograd statement of the update that learner_test
# compares with). A stand-in env and policy (learn_test_support.hpp) keep them independent of
# spa::flocking and spa::apf, and fast.
spa_add_test(NAME learn_test
  SOURCES
    learn_config_test.cpp
    algorithm_registry_test.cpp
    replay_buffer_test.cpp
    checkpoint_file_test.cpp
    flat_adam_test.cpp
    action_box_test.cpp
    mlp_test.cpp
    learner_test.cpp
    reference_update.cpp
    ppo_rollout_test.cpp
    ppo_learner_test.cpp
    reference_ppo_update.cpp
    network_backend_test.cpp
    torch_modules_test.cpp
    torch_backend_test.cpp
    behaviour_cloning_test.cpp
    trained_policy_test.cpp
    onnx_export_test.cpp
    trainer_state_test.cpp
    trainer_test.cpp
    learning_test.cpp
  LIBS spa::learn spa::learn_torch)
# the torch precompiled header of spa_learn_torch, parsed once for both targets
target_precompile_headers(learn_test REUSE_FROM spa_learn_torch)
# an executable compiles as -fPIE, the library as -fPIC; GCC uses a PCH only under the same
# setting, and -fPIC code links into a PIE just as well
target_compile_options(learn_test PRIVATE -fPIC)
