# --- spa::apf: APF actions per second, single thread ---
add_executable(apf_benchmark apf_benchmark.cpp)
target_link_libraries(apf_benchmark PRIVATE spa::apf spa_options)
# env steps/s and resets/s on one thread (owner: env)
add_executable(env_benchmark env_benchmark.cpp)
target_link_libraries(env_benchmark PRIVATE spa::env spa_options)

add_executable(eval_benchmark eval_benchmark.cpp)
target_link_libraries(eval_benchmark PRIVATE spa::core spa::env spa::apf spa_options)
