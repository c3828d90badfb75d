# Every dependency comes from Debian 12's archive (see scripts/setup.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog 1.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
if(SPA_BUILD_LEARN AND SPA_WITH_TORCH)
  find_package(Torch REQUIRED)
endif()
# the torch backend and the state-dict export: only with the learners and LibTorch
if(SPA_BUILD_LEARN AND SPA_WITH_TORCH)
  set(SPA_HAVE_TORCH ON)
else()
  set(SPA_HAVE_TORCH OFF)
endif()
if(SPA_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
endif()

# Python bindings: Debian's interpreter (which python3-numpy and python3-pybind11 serve) unless
# Python_EXECUTABLE names another
set(SPA_HAVE_PYTHON OFF)
if(NOT SPA_BUILD_PYTHON STREQUAL "OFF")
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  if(SPA_BUILD_PYTHON STREQUAL "ON")
    find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
    find_package(pybind11 2.6 CONFIG REQUIRED)
  else()
    find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
    if(Python_FOUND)
      find_package(pybind11 2.6 CONFIG QUIET)
    endif()
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(SPA_HAVE_PYTHON ON)
    set(SPA_PYTHON_INSTALL_DIR auto CACHE STRING
      "where cmake --install puts the spa_marl package, relative to the install prefix; auto: where \
Debian's python3 of that prefix looks (tools/python/CMakeLists.txt)")
    # the fixed default of before, which Debian's python3 searches under /usr alone: a build
    # configured with it moves to auto, which gives the same under /usr
    if(SPA_PYTHON_INSTALL_DIR STREQUAL "lib/python3/dist-packages")
      set_property(CACHE SPA_PYTHON_INSTALL_DIR PROPERTY VALUE auto)
    endif()
  else()
    message(STATUS "spa_marl Python package not built: Python 3 development files or pybind11 missing")
  endif()
endif()
