# --- spa::apf: APF actions per second, single thread ---
add_executable(apf_benchmark apf_benchmark.cpp)
target_link_libraries(apf_benchmark PRIVATE spa::apf spa_options)
# env steps/s and resets/s on one thread (owner: env)
add_executable(env_benchmark env_benchmark.cpp)
target_link_libraries(env_benchmark PRIVATE spa::flocking spa_options)

add_executable(eval_benchmark eval_benchmark.cpp)
target_link_libraries(eval_benchmark PRIVATE spa::core spa::flocking spa::apf spa_options)

# --- spa::learn (issue 4): update cost, acting latency, training speed, memory ---
if(SPA_HAVE_TORCH)
  # the per-agent LibTorch baseline is the tests' autograd statement of the update; x86 only (its
  # FMA-peak loops are SSE, AVX2 and AVX-512 intrinsics)
  if(SPA_X86)
    # the portable kernel with FMA at two vector widths: one source, built once per width
    add_library(portable_gemm_fma256 OBJECT portable_gemm_fma.cpp)
    target_compile_options(portable_gemm_fma256 PRIVATE -mavx2 -mfma -O3)
    add_library(portable_gemm_fma128 OBJECT portable_gemm_fma.cpp)
    target_compile_options(portable_gemm_fma128 PRIVATE -mfma -mprefer-vector-width=128 -O3)
    foreach(width 256 128)
      target_compile_definitions(portable_gemm_fma${width} PRIVATE SPA_PORTABLE_GEMM=portable_gemm_fma${width})
      target_link_libraries(portable_gemm_fma${width} PRIVATE spa::nn spa_options)
    endforeach()
    add_executable(learn_benchmark learn_benchmark.cpp ${PROJECT_SOURCE_DIR}/tests/reference_update.cpp
      $<TARGET_OBJECTS:portable_gemm_fma256> $<TARGET_OBJECTS:portable_gemm_fma128>)
    target_include_directories(learn_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_link_libraries(learn_benchmark PRIVATE spa::learn spa::learn_torch spa::flocking spa::apf spa_options)
    target_compile_definitions(learn_benchmark PRIVATE SPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_precompile_headers(learn_benchmark REUSE_FROM spa_learn_torch)
    target_compile_options(learn_benchmark PRIVATE -fPIC)  # the PCH was built -fPIC
  endif()

  # --- issue 45: the PPO update against Python PyTorch's, and the whole MAPPO loop's env steps/s ---
  add_executable(ppo_benchmark ppo_benchmark.cpp ${PROJECT_SOURCE_DIR}/tests/reference_ppo_update.cpp)
  target_include_directories(ppo_benchmark PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(ppo_benchmark PRIVATE spa::learn spa::learn_torch spa::experiment spa_options)
  target_compile_definitions(ppo_benchmark PRIVATE SPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_precompile_headers(ppo_benchmark REUSE_FROM spa_learn_torch)
  target_compile_options(ppo_benchmark PRIVATE -fPIC)

  # --- issue 13: env, APF and update cost against the number of agents ---
  add_executable(scaling_benchmark scaling_benchmark.cpp)
  target_link_libraries(scaling_benchmark PRIVATE spa::learn spa::learn_torch spa::flocking spa::apf spa_options)
  target_precompile_headers(scaling_benchmark REUSE_FROM spa_learn_torch)
  target_compile_options(scaling_benchmark PRIVATE -fPIC)

endif()
if(SPA_BUILD_LEARN)
  # --- issue 35: the cost of a swarm, n = 12 to 192 (torch-free: the learners run on spa::nn) ---
  add_executable(swarm_benchmark swarm_benchmark.cpp)
  target_link_libraries(swarm_benchmark PRIVATE spa::learn spa::flocking spa::apf spa_options)
endif()

# --- issue 34: MPE's simple_spread, our step against MPE2's Python step, and B clones' env-steps/s
add_executable(mpe_spread_benchmark mpe_spread_benchmark.cpp)
target_link_libraries(mpe_spread_benchmark PRIVATE spa::mpe_spread spa_options)
target_compile_definitions(mpe_spread_benchmark PRIVATE SPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
