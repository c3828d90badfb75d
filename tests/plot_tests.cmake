# --- spa::plot ---
spa_add_test(NAME plot_test
  SOURCES svg_chart_test.cpp run_curves_test.cpp
  LIBS spa::plot)
