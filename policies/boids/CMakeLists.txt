# spa::boids: Reynolds' boids as a sub-optimal policy (a prior for SPA-MARL)
add_library(spa_boids
  boids_policy.cpp
)
add_library(spa::boids ALIAS spa_boids)
spa_export_library(spa_boids boids)
# the APF controller decodes the observation and supplies the rangefinder avoidance term
target_link_libraries(spa_boids PUBLIC spa::apf PRIVATE $<BUILD_INTERFACE:spa_options>)
