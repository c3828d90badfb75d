add_library(spa_core
  types.cpp
  rng.cpp
  config_io.cpp
  config_fields.cpp
  evaluator.cpp
  vec_env.cpp
  xml.cpp
  run_lock.cpp
  run_dir.cpp
  run_paths.cpp
  event_file.cpp
  ${PROJECT_BINARY_DIR}/generated/version.cpp
)
# the version and commit (core/version.hpp), rewritten at every build only when they change
add_custom_target(spa_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${PROJECT_BINARY_DIR}/generated/version.cpp
          -DSPA_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/SpaVersion.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/version.cpp
  COMMENT "spa version and commit"
  VERBATIM)
add_library(spa::core ALIAS spa_core)
spa_export_library(spa_core core)
target_link_libraries(spa_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads
  PRIVATE $<BUILD_INTERFACE:spa_options>)
add_dependencies(spa_core spa_version)
