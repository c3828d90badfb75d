add_library(spa_plot
  svg_chart.cpp
  run_curves.cpp
)
add_library(spa::plot ALIAS spa_plot)
target_include_directories(spa_plot PUBLIC ${PROJECT_SOURCE_DIR}/libspa)
# spa::core only for its strict JSON reading of config.json; no env, no torch
target_link_libraries(spa_plot PUBLIC spa::core PRIVATE spa_options)
