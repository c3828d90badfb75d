cmake_minimum_required(VERSION 3.20)
project(spa_marl VERSION 0.1.0 LANGUAGES CXX)

option(SPA_BUILD_TESTS "Build the Catch2 test suite" ${PROJECT_IS_TOP_LEVEL})
option(SPA_BUILD_BENCHMARKS "Build the benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(SPA_BUILD_LEARN "Build the LibTorch learners (spa::learn) and spa-cli train" ON)
option(SPA_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(SPA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(SPA_BUILD_PYTHON AUTO CACHE STRING
  "Build the Python package spa_marl: ON, OFF, or AUTO (when Python 3 and pybind11 are found)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SpaCompilerOptions)
include(SpaDependencies)

add_subdirectory(libspa/core)
add_subdirectory(environments/flocking)
add_subdirectory(policies/apf)
add_subdirectory(policies/baselines)
add_subdirectory(policies/boids)
add_subdirectory(policies/olfati_saber)
add_subdirectory(libspa/plot)
# the learners (only with SPA_BUILD_LEARN; their torch-free config section always), the
# experiment document spa-cli shares with the Python package, and spa-cli (whose
# train/evaluate-a-run paths need the learners)
add_subdirectory(libspa/learn)
add_subdirectory(libspa/experiment)
add_subdirectory(tools/spa-cli)
if(SPA_HAVE_PYTHON)
  add_subdirectory(tools/python)
endif()

if(SPA_BUILD_TESTS)
  enable_testing()
  include(SpaTest)
  add_subdirectory(tests)
endif()
if(SPA_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
