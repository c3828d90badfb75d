# spa::learn_config: the learner's and trainer's config sections, torch-free, so that builds
# without LibTorch (the sanitizer build, the Python package there) read the same documents.
add_library(spa_learn_config STATIC learn_config.cpp algorithm_registry.cpp ppo_config.cpp)
add_library(spa::learn_config ALIAS spa_learn_config)
spa_export_library(spa_learn_config learn_config)
target_link_libraries(spa_learn_config PUBLIC spa::core PRIVATE $<BUILD_INTERFACE:spa_options>)
if(NOT SPA_BUILD_LEARN)
  return()
endif()

# spa::learn: the learners, their training loops, checkpoints and the trained-actor policy,
# torch-free (the native backend; spa::learn_torch adds the torch one).
add_library(spa_learn
  network_backend.cpp
  replay_buffer.cpp
  checkpoint_file.cpp
  mini_batch.cpp
  learner.cpp
  learner_checkpoint.cpp
  behaviour_cloning.cpp
  trained_policy.cpp
  onnx_export.cpp
  trainer_state.cpp
  training_run.cpp
  off_policy_run.cpp
  rl_loop.cpp
  bc_pipeline.cpp
  ppo_rollout.cpp
  ppo_learner.cpp
  ppo_run.cpp
  trainer.cpp
)
add_library(spa::learn ALIAS spa_learn)
spa_export_library(spa_learn learn)
target_link_libraries(spa_learn PUBLIC spa::core spa::nn spa::learn_config PRIVATE $<BUILD_INTERFACE:spa_options>)
