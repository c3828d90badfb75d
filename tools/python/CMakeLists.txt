# The Python package spa_marl: the C++ extension spa_marl._core plus the package's Python files,
# laid out in <build>/python/spa_marl so that PYTHONPATH=<build>/python imports it in place.
set(SPA_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
pybind11_add_module(spa_marl_core MODULE module.cpp arrays.cpp env_extras.cpp)
set_target_properties(spa_marl_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${SPA_PYTHON_DIR}/spa_marl)
target_link_libraries(spa_marl_core PRIVATE spa::experiment spa::core spa::env spa::mpe_spread
                      spa::apf spa::baselines spa_options)
if(TARGET spa::learn)
  target_link_libraries(spa_marl_core PRIVATE spa::learn)
  target_compile_definitions(spa_marl_core PRIVATE SPA_HAVE_LEARN)
endif()

set(SPA_PYTHON_FILES __init__.py _config.py _render.py _spaces.py envs.py policies.py torch_actor.py)
foreach(f IN LISTS SPA_PYTHON_FILES)
  configure_file(spa_marl/${f} ${SPA_PYTHON_DIR}/spa_marl/${f} COPYONLY)
endforeach()

install(TARGETS spa_marl_core LIBRARY DESTINATION ${SPA_PYTHON_INSTALL_DIR}/spa_marl)
list(TRANSFORM SPA_PYTHON_FILES PREPEND spa_marl/)
install(FILES ${SPA_PYTHON_FILES} DESTINATION ${SPA_PYTHON_INSTALL_DIR}/spa_marl)
