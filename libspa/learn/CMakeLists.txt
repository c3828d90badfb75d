# spa::learn: the only target that includes torch. Its public headers for the CLI
# (learn_config.hpp, trainer.hpp, trained_policy.hpp) do not include torch.
add_library(spa_learn
  learn_config.cpp
  replay_buffer.cpp
  checkpoint_file.cpp
  flat_adam.cpp
  fast_math.cpp
  fast_math_avx2.cpp
  batched_mlp.cpp
  learner.cpp
  behaviour_cloning.cpp
  trained_policy.cpp
  trainer.cpp
)
add_library(spa::learn ALIAS spa_learn)
target_include_directories(spa_learn PUBLIC ${PROJECT_SOURCE_DIR}/libspa)
target_link_libraries(spa_learn PUBLIC spa::core ${TORCH_LIBRARIES} PRIVATE spa_options)
# torch/torch.h costs ~20 s per translation unit; parse it once
target_precompile_headers(spa_learn PRIVATE <torch/torch.h>)
# the AVX2 kernels are picked at run time (fast_math.cpp), so only this file targets AVX2; it
# includes no torch, so it skips the precompiled header. -fno-trapping-math lets GCC turn the
# kernels' clamps into vector selects (NaN still propagates: tested)
set_source_files_properties(fast_math_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx2;-mfma;-O3;-fno-trapping-math"
  SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(fast_math.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math" SKIP_PRECOMPILE_HEADERS ON)
