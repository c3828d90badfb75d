add_library(spa_plot
  svg_chart.cpp
  run_curves.cpp
)
add_library(spa::plot ALIAS spa_plot)
spa_export_library(spa_plot plot)
# spa::core only for its strict JSON reading of config.json; no env, no torch
target_link_libraries(spa_plot PUBLIC spa::core PRIVATE $<BUILD_INTERFACE:spa_options>)
