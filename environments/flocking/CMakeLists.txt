add_library(spa_flocking
  flocking_config.cpp
  flocking_spec.cpp
  flocking_layout.cpp
  geometry.cpp
  cell_grid.cpp
  flocking_env.cpp
  episode_render.cpp
  episode_raster.cpp
)
add_library(spa::flocking ALIAS spa_flocking)
spa_export_library(spa_flocking flocking)
target_link_libraries(spa_flocking PUBLIC spa::core Threads::Threads PRIVATE $<BUILD_INTERFACE:spa_options>)
