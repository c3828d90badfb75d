# The Python package spa_marl: the C++ extension spa_marl._core plus the package's Python files,
# laid out in <build>/python/spa_marl so that PYTHONPATH=<build>/python imports it in place.
set(SPA_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
pybind11_add_module(spa_marl_core MODULE module.cpp arrays.cpp env_extras.cpp)
set_target_properties(spa_marl_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${SPA_PYTHON_DIR}/spa_marl)
target_link_libraries(spa_marl_core PRIVATE spa::experiment spa::core spa::flocking spa::mpe_spread
                      spa::apf spa::baselines spa_options)
if(TARGET spa::learn)
  target_link_libraries(spa_marl_core PRIVATE spa::learn)
  target_compile_definitions(spa_marl_core PRIVATE SPA_HAVE_LEARN)
endif()

set(SPA_PYTHON_FILES __init__.py _config.py _render.py _spaces.py envs.py policies.py torch_actor.py)
foreach(f IN LISTS SPA_PYTHON_FILES)
  configure_file(spa_marl/${f} ${SPA_PYTHON_DIR}/spa_marl/${f} COPYONLY)
endforeach()

list(TRANSFORM SPA_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/spa_marl/)
if(NOT SPA_PYTHON_INSTALL_DIR STREQUAL "auto")
  install(TARGETS spa_marl_core LIBRARY DESTINATION ${SPA_PYTHON_INSTALL_DIR}/spa_marl)
  install(FILES ${SPA_PYTHON_FILES} DESTINATION ${SPA_PYTHON_INSTALL_DIR}/spa_marl)
else()
  # The prefix is known only when installing (cmake --install --prefix P), and where Debian's
  # python3 finds a package depends on it: P = /usr (the Debian package; CPack stages it under
  # .../usr) -> lib/python3/dist-packages; /usr/local -> lib/python3.X/dist-packages; any other P
  # -> lib/python3.X/site-packages, which is ~/.local's user site (README's --prefix ~/.local) and
  # a venv's (python3 -m venv P). Elsewhere PYTHONPATH=P/<that dir> (install_test.sh checks them).
  set(versioned python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR})
  list(JOIN SPA_PYTHON_FILES "\" \"" quoted_files)
  install(CODE "
    if(CMAKE_INSTALL_PREFIX MATCHES \"(^|/)usr/?$\")
      set(spa_python_dir lib/python3/dist-packages)
    elseif(CMAKE_INSTALL_PREFIX MATCHES \"(^|/)usr/local/?$\")
      set(spa_python_dir lib/${versioned}/dist-packages)
    else()
      set(spa_python_dir lib/${versioned}/site-packages)
    endif()
    file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/\${spa_python_dir}/spa_marl\" TYPE MODULE
         FILES \"$<TARGET_FILE:spa_marl_core>\")
    file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/\${spa_python_dir}/spa_marl\" TYPE FILE
         FILES \"${quoted_files}\")
    message(STATUS \"spa_marl (Python) in \${CMAKE_INSTALL_PREFIX}/\${spa_python_dir}: found by ${Python_EXECUTABLE} \"
                   \"under /usr, /usr/local and ~/.local; under another prefix set PYTHONPATH to it\")
  ")
endif()
