add_library(spa_env
  flocking_config.cpp
  flocking_spec.cpp
  flocking_layout.cpp
  geometry.cpp
  cell_grid.cpp
  flocking_env.cpp
  episode_render.cpp
  episode_raster.cpp
)
add_library(spa::env ALIAS spa_env)
spa_export_library(spa_env env)
target_link_libraries(spa_env PUBLIC spa::core Threads::Threads PRIVATE $<BUILD_INTERFACE:spa_options>)
