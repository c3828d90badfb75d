add_library(spa_apf
  apf_config.cpp
  apf_policy.cpp
)
add_library(spa::apf ALIAS spa_apf)
spa_export_library(spa_apf apf)
# only the config struct of the env: the policy sees nothing but observations
target_link_libraries(spa_apf PUBLIC spa::core spa::flocking PRIVATE $<BUILD_INTERFACE:spa_options>)
