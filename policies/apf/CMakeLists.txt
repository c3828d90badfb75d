add_library(spa_apf
  apf_config.cpp
  apf_policy.cpp
)
add_library(spa::apf ALIAS spa_apf)
target_include_directories(spa_apf PUBLIC ${PROJECT_SOURCE_DIR}/policies)
# only the config struct of the env: the policy sees nothing but observations
target_link_libraries(spa_apf PUBLIC spa::core spa::env PRIVATE spa_options)
