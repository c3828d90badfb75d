# spa::mpe_spread: MPE2's simple_spread_v3 (cooperative navigation), continuous actions
add_library(spa_mpe_spread
  mpe_spread_config.cpp
  mpe_spread_spec.cpp
  mpe_spread_env.cpp
  mpe_spread_render.cpp
)
add_library(spa::mpe_spread ALIAS spa_mpe_spread)
spa_export_library(spa_mpe_spread mpe_spread)
target_link_libraries(spa_mpe_spread PUBLIC spa::core PRIVATE $<BUILD_INTERFACE:spa_options>)
