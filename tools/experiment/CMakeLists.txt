# spa::experiment: the experiment document (env_name, the env's sections, eval, learner, train),
# the registry of environments (env_registry.hpp; one *_entry.cpp per env) and the built-in
# policies by name; shared by spa-cli and the Python package, torch-free. It sits above
# environments/ and policies/: libspa includes neither.
add_library(spa_experiment STATIC
  best_checkpoint.cpp
  env_registry.cpp
  experiment.cpp
  flocking_entry.cpp
  mpe_spread_entry.cpp
)
add_library(spa::experiment ALIAS spa_experiment)
spa_export_library(spa_experiment experiment)
target_link_libraries(spa_experiment PUBLIC spa::core spa::learn_config spa::flocking spa::apf spa::boids
                      spa::olfati_saber spa::baselines spa::mpe_spread spa::spread_policies
                      PRIVATE $<BUILD_INTERFACE:spa_options>)
