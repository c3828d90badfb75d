# spa::spread_policies: the simple_spread priors (nearest landmark, one-to-one assignment)
add_library(spa_spread_policies
  spread_policies.cpp
)
add_library(spa::spread_policies ALIAS spa_spread_policies)
spa_export_library(spa_spread_policies spread_policies)
target_link_libraries(spa_spread_policies PUBLIC spa::core spa::mpe_spread PRIVATE $<BUILD_INTERFACE:spa_options>)
