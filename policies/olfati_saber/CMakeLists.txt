# spa::olfati_saber: Olfati-Saber's flocking algorithm as a sub-optimal policy (a prior for SPA-MARL)
add_library(spa_olfati_saber
  olfati_saber_policy.cpp
)
add_library(spa::olfati_saber ALIAS spa_olfati_saber)
spa_export_library(spa_olfati_saber olfati_saber)
# the APF controller decodes the observation (heading, rays) and maps forces into the box
target_link_libraries(spa_olfati_saber PUBLIC spa::apf PRIVATE $<BUILD_INTERFACE:spa_options>)
