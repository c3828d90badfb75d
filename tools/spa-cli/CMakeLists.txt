# spa-cli builds with or without the learners: without them (SPA_BUILD_LEARN=OFF, the sanitizer
# build) train, evaluate/render/export --run and a sweep's training say that this build has no
# learner; evaluate --policy, render, config, plot and sweep --aggregate-only work as usual
add_executable(spa-cli
  main.cpp
  interrupt.cpp
  common.cpp
  cmd_evaluate.cpp
  cmd_config.cpp
  cmd_render.cpp
  cmd_plot.cpp
  cmd_sweep.cpp
  cmd_export.cpp
  cmd_report.cpp
  sweep_plan.cpp
  sweep_run.cpp
  sweep_aggregate.cpp
  sweep_slurm.cpp
)
target_include_directories(spa-cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spa-cli PRIVATE spa::experiment spa::core spa::env spa::apf spa::baselines spa::plot
                      CLI11::CLI11 spa_options)
if(SPA_BUILD_LEARN)
  target_sources(spa-cli PRIVATE cmd_train.cpp)
  target_link_libraries(spa-cli PRIVATE spa::learn)
  # as for fuzz_test and the Python module: defined when the learners are there (#ifdef)
  target_compile_definitions(spa-cli PRIVATE SPA_HAVE_LEARN)
else()
  target_sources(spa-cli PRIVATE cmd_train_unavailable.cpp)
endif()
