# A learner family of its own, built against an installed spa-marl (cmake --install, or the .deb):
#   cmake -S examples/custom_algorithm -B build-es -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.20)
project(spa_es LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(spa 0.1 REQUIRED)

# the family needs spa::learn (the run around it, the networks); the program spa::cli
add_library(es STATIC es.cpp)
target_link_libraries(es PUBLIC spa::learn)
target_compile_options(es PRIVATE -Wall -Wextra)

add_executable(es-cli main.cpp)
target_link_libraries(es-cli PRIVATE es spa::cli)
