# spa::learn_config: the learner's and trainer's config sections, torch-free, so that builds
# without LibTorch (the sanitizer build, the Python package there) read the same documents.
add_library(spa_learn_config STATIC learn_config.cpp)
add_library(spa::learn_config ALIAS spa_learn_config)
spa_export_library(spa_learn_config learn_config ${PROJECT_SOURCE_DIR}/libspa)
target_link_libraries(spa_learn_config PUBLIC spa::core PRIVATE $<BUILD_INTERFACE:spa_options>)
if(NOT SPA_BUILD_LEARN)
  return()
endif()

# spa::learn: the only target that includes torch. Its public headers for the CLI
# (learn_config.hpp, trainer.hpp, trained_policy.hpp) do not include torch.
add_library(spa_learn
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
  rl_loop.cpp
  bc_pipeline.cpp
  trainer.cpp
)
add_library(spa::learn ALIAS spa_learn)
spa_export_library(spa_learn learn ${PROJECT_SOURCE_DIR}/libspa)
target_link_libraries(spa_learn PUBLIC spa::core spa::nn spa::learn_config ${TORCH_LIBRARIES} PRIVATE $<BUILD_INTERFACE:spa_options>)
# torch/torch.h costs ~20 s per translation unit; parse it once
target_precompile_headers(spa_learn PRIVATE <torch/torch.h>)
# the torch-free sources skip the precompiled header
set_source_files_properties(mini_batch.cpp learner.cpp learner_checkpoint.cpp behaviour_cloning.cpp
  replay_buffer.cpp checkpoint_file.cpp trainer_state.cpp onnx_export.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
