# The experiment document (every component's config as one JSON), shared by spa-cli and the
# Python module
add_library(spa_experiment STATIC experiment.cpp)
add_library(spa::experiment ALIAS spa_experiment)
target_include_directories(spa_experiment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spa_experiment PUBLIC spa::core spa::env spa::apf spa::boids spa::olfati_saber
                      spa::baselines spa::learn_config PRIVATE spa_options)
if(NOT SPA_BUILD_LEARN)
  return()
endif()

add_executable(spa-cli
  main.cpp
  interrupt.cpp
  common.cpp
  cmd_evaluate.cpp
  cmd_config.cpp
  cmd_render.cpp
  cmd_train.cpp
  cmd_plot.cpp
  cmd_sweep.cpp
  cmd_export.cpp
  sweep.cpp
)
target_include_directories(spa-cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spa-cli PRIVATE spa::experiment spa::core spa::env spa::apf spa::baselines spa::learn spa::plot CLI11::CLI11 spa_options)
