add_library(spa_env
  flocking_config.cpp
  flocking_spec.cpp
  flocking_layout.cpp
  geometry.cpp
  cell_grid.cpp
  flocking_env.cpp
  flocking_vec_env.cpp
  episode_render.cpp
  episode_raster.cpp
)
add_library(spa::env ALIAS spa_env)
target_include_directories(spa_env PUBLIC ${PROJECT_SOURCE_DIR}/environments)
target_link_libraries(spa_env PUBLIC spa::core Threads::Threads PRIVATE spa_options)
