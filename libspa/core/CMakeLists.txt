add_library(spa_core
  types.cpp
  rng.cpp
  config_io.cpp
  evaluator.cpp
  vec_env.cpp
  xml.cpp
  run_lock.cpp
  run_dir.cpp
  run_paths.cpp
)
add_library(spa::core ALIAS spa_core)
target_include_directories(spa_core PUBLIC ${PROJECT_SOURCE_DIR}/libspa)
target_link_libraries(spa_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads
  PRIVATE spa_options)
