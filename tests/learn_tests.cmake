# spa::learn tests: one file per source file of libspa/learn. A stand-in env and policy
# (learn_test_support.hpp) keep them independent of spa::env and spa::apf, and fast.
spa_add_test(NAME learn_test
  SOURCES
    learn_config_test.cpp
    replay_buffer_test.cpp
    checkpoint_file_test.cpp
    flat_adam_test.cpp
    fast_math_test.cpp
    cpu_isa_test.cpp
    small_gemm_test.cpp
    action_box_test.cpp
    batched_mlp_test.cpp
    learner_test.cpp
    behaviour_cloning_test.cpp
    trained_policy_test.cpp
    trainer_state_test.cpp
    trainer_test.cpp
    learning_test.cpp
  LIBS spa::learn)
# the torch precompiled header of spa_learn, parsed once for both targets
target_precompile_headers(learn_test REUSE_FROM spa_learn)
# an executable compiles as -fPIE, the library as -fPIC; GCC uses a PCH only under the same
# setting, and -fPIC code links into a PIE just as well
target_compile_options(learn_test PRIVATE -fPIC)
