# spa::experiment: the experiment document (every component's config as one JSON, its presets)
# and the hand-written policies by name; shared by spa-cli and the Python package, torch-free
add_library(spa_experiment STATIC experiment.cpp)
add_library(spa::experiment ALIAS spa_experiment)
target_include_directories(spa_experiment PUBLIC ${PROJECT_SOURCE_DIR}/libspa)
target_link_libraries(spa_experiment PUBLIC spa::core spa::env spa::apf spa::boids spa::olfati_saber
                      spa::baselines spa::learn_config PRIVATE spa_options)
