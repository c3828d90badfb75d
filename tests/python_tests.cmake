# The Python package's pytest files, one ctest entry each, run against the build tree's
# spa_marl (and spa-cli where this build has it: the cases that compare with spa-cli, or need a
# trained run, skip without it). Skipped with the reason where the package could not be built.
set(SPA_PYTHON_TESTS env vec_env conformance policies readme mpe_spread autoreset ppo_runs)
if(SPA_HAVE_PYTHON)
  set(env "PYTHONPATH=${PROJECT_BINARY_DIR}/python;OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
  # a spa-cli without learners cannot train the runs those cases need: they skip as without one
  if(TARGET spa-cli AND SPA_BUILD_LEARN)
    list(APPEND env "SPA_CLI=$<TARGET_FILE:spa-cli>")
  endif()
  # a spa-cli without LibTorch (SPA_WITH_TORCH=OFF) trains, but writes no state dict
  if(SPA_HAVE_TORCH)
    list(APPEND env "SPA_CLI_HAS_TORCH=1")
  endif()
  if(SPA_SANITIZE)
    # the interpreter is not instrumented: the sanitizer runtime must be loaded first, with
    # libstdc++ beside it (else ASan cannot find the __cxa_throw it intercepts, and every C++
    # exception aborts); Python's own allocations at exit are not leaks of ours
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE asan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                    OUTPUT_VARIABLE stdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND env "LD_PRELOAD=${asan} ${stdcxx}" "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  foreach(name ${SPA_PYTHON_TESTS})
    add_test(NAME python_${name}
             COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/run_pytest.py
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${name}.py
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set(test_env "${env}")
    if(SPA_SANITIZE AND name STREQUAL "readme")
      # the README's example trains 2 000 episodes: a minute under ASan for no memory check the
      # other cases lack; the build without the sanitizers runs it
      list(FILTER test_env EXCLUDE REGEX "^SPA_CLI=")
    endif()
    set_tests_properties(python_${name} PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT "${test_env}")
  endforeach()
  if(NOT SPA_SANITIZE)
    add_test(NAME python_install
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/install_test.sh ${PROJECT_BINARY_DIR}
                     ${Python_EXECUTABLE} ${SPA_PYTHON_INSTALL_DIR})
  endif()
else()
  foreach(name ${SPA_PYTHON_TESTS})
    add_test(NAME python_${name}
             COMMAND sh -c "echo 'skipped: spa_marl was not built (Python 3 development files or pybind11 missing; Debian: python3-dev pybind11-dev)'; exit 77")
    set_tests_properties(python_${name} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
endif()
