# spa::cli: spa-cli's commands as a library (cli.hpp), which spa-cli is over the built-in envs and
# a program with envs of its own links (examples/custom_env). It builds with or without the
# learners: without them (SPA_BUILD_LEARN=OFF, the sanitizer build) train, evaluate/render/export
# --run and a sweep's training say that this build has no learner; evaluate --policy, render,
# config, plot and sweep --aggregate-only work as usual
add_library(spa_cli STATIC
  cli.cpp
  interrupt.cpp
  common.cpp
  deferred_file_sink.cpp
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
add_library(spa::cli ALIAS spa_cli)
# the commands' own headers (commands.hpp, common.hpp, ...) stay private; cli.hpp is public as
# <spa/spa-cli/cli.hpp>, here as installed
target_include_directories(spa_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
spa_header_folder(spa-cli ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(spa_cli PUBLIC $<BUILD_INTERFACE:${SPA_BUILD_INCLUDEDIR}>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(spa_cli PROPERTIES EXPORT_NAME cli)
target_link_libraries(spa_cli PUBLIC spa::experiment spa::core spa::flocking spa::apf spa::baselines spa::plot
                      PRIVATE CLI11::CLI11 $<BUILD_INTERFACE:spa_options>)
if(SPA_BUILD_LEARN)
  target_sources(spa_cli PRIVATE cmd_train.cpp)
  target_link_libraries(spa_cli PUBLIC spa::learn)
  # as for fuzz_test and the Python module: defined when the learners are there (#ifdef)
  target_compile_definitions(spa_cli PRIVATE SPA_HAVE_LEARN)
  if(SPA_HAVE_TORCH)
    # learner.backend = torch and export --format torch
    target_link_libraries(spa_cli PUBLIC spa::learn_torch)
    target_compile_definitions(spa_cli PRIVATE SPA_HAVE_TORCH)
  endif()
else()
  target_sources(spa_cli PRIVATE cmd_train_unavailable.cpp)
endif()

add_executable(spa-cli main.cpp)
target_link_libraries(spa-cli PRIVATE spa::cli $<BUILD_INTERFACE:spa_options>)

install(TARGETS spa_cli EXPORT spaTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES cli.hpp DESTINATION ${SPA_INSTALL_INCLUDEDIR}/spa-cli)
install(TARGETS spa-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
