# A project of its own, built against an installed spa-marl (cmake --install, or the .deb):
#   cmake -S examples/custom_env -B build-example -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.20)
project(spa_rendezvous LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(spa 0.1 REQUIRED)

# the env and its controller need only spa::core; the registry entry spa::experiment
add_library(rendezvous STATIC rendezvous.cpp rendezvous_entry.cpp)
target_link_libraries(rendezvous PUBLIC spa::core spa::experiment)
target_compile_options(rendezvous PRIVATE -Wall -Wextra)

add_executable(rendezvous-cli main.cpp)
target_link_libraries(rendezvous-cli PRIVATE rendezvous spa::cli)
