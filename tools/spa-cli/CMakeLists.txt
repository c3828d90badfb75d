add_executable(spa-cli
  main.cpp
  interrupt.cpp
  experiment.cpp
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
target_link_libraries(spa-cli PRIVATE spa::core spa::env spa::apf spa::baselines spa::learn spa::plot CLI11::CLI11 spa_options)
