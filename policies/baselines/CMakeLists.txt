# spa::baselines: reference policies that bound the reward scale (standing still, crashing)
add_library(spa_baselines
  baseline_policies.cpp
)
add_library(spa::baselines ALIAS spa_baselines)
spa_export_library(spa_baselines baselines)
# the APF controller decodes the observation (heading, rays) and maps forces into the box
target_link_libraries(spa_baselines PUBLIC spa::core spa::flocking PRIVATE $<BUILD_INTERFACE:spa_options>)
