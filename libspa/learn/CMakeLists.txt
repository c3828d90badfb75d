# spa::learn_config: the learner's and trainer's config sections, torch-free, so that builds
# without LibTorch (the sanitizer build, the Python package there) read the same documents.
add_library(spa_learn_config STATIC learn_config.cpp)
add_library(spa::learn_config ALIAS spa_learn_config)
target_include_directories(spa_learn_config PUBLIC ${PROJECT_SOURCE_DIR}/libspa)
target_link_libraries(spa_learn_config PUBLIC spa::core PRIVATE spa_options)
if(NOT SPA_BUILD_LEARN)
  return()
endif()

# spa::learn: the only target that includes torch. Its public headers for the CLI
# (learn_config.hpp, trainer.hpp, trained_policy.hpp) do not include torch.
add_library(spa_learn
  replay_buffer.cpp
  checkpoint_file.cpp
  flat_adam.cpp
  flat_adam_avx2.cpp
  flat_adam_avx512.cpp
  cpu_isa.cpp
  fast_math.cpp
  fast_math_avx2.cpp
  fast_math_avx512.cpp
  small_gemm.cpp
  small_gemm_avx2.cpp
  small_gemm_avx512.cpp
  batched_mlp.cpp
  learner.cpp
  reference_update.cpp
  behaviour_cloning.cpp
  trained_policy.cpp
  trainer_state.cpp
  training_run.cpp
  rl_loop.cpp
  bc_pipeline.cpp
  trainer.cpp
)
add_library(spa::learn ALIAS spa_learn)
target_include_directories(spa_learn PUBLIC ${PROJECT_SOURCE_DIR}/libspa)
target_link_libraries(spa_learn PUBLIC spa::core spa::learn_config ${TORCH_LIBRARIES} PRIVATE spa_options)
# torch/torch.h costs ~20 s per translation unit; parse it once
target_precompile_headers(spa_learn PRIVATE <torch/torch.h>)
# the AVX-512 and AVX2 kernels are picked at run time (cpu_isa.cpp; SPA_ISA forces one), so only
# these files target those instruction sets; they include no torch, so they skip the precompiled
# header. All builds give the same bits: their fmas are written out and spa_options turns off
# the compiler's own contraction (-ffp-contract=off). -fno-trapping-math lets GCC turn the tanh
# kernel's selects into vector blends, without which it does not vectorise (NaN still
# propagates: tested)
set(SPA_AVX2_FLAGS -mavx2 -mfma)
set(SPA_AVX512_FLAGS -mavx512f -mavx512vl -mfma -mprefer-vector-width=512)
set_source_files_properties(fast_math_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "${SPA_AVX2_FLAGS};-O3;-fno-trapping-math" SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(fast_math_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "${SPA_AVX512_FLAGS};-O3;-fno-trapping-math" SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(fast_math.cpp PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-trapping-math" SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(small_gemm_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "${SPA_AVX2_FLAGS};-O3" SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(small_gemm_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "${SPA_AVX512_FLAGS};-O3" SKIP_PRECOMPILE_HEADERS ON)
# Adam's loop vectorises only without errno on sqrt (its argument is never negative)
set_source_files_properties(flat_adam.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno"
  SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(flat_adam_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "${SPA_AVX2_FLAGS};-O3;-fno-math-errno" SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(flat_adam_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "${SPA_AVX512_FLAGS};-O3;-fno-math-errno" SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(cpu_isa.cpp trainer_state.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
set_source_files_properties(small_gemm.cpp PROPERTIES
  COMPILE_OPTIONS "-O3" SKIP_PRECOMPILE_HEADERS ON)
