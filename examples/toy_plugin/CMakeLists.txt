# An out-of-tree Meniscus plugin: builds against an installed Meniscus or a build tree
# (cmake -S . -B build -DMeniscus_DIR=/path/to/meniscus/build).
cmake_minimum_required(VERSION 3.20)
project(toy_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Meniscus REQUIRED)
add_library(toy_plugin MODULE linear_damping.cpp capped_csf.cpp)
target_link_libraries(toy_plugin PRIVATE meniscus::core)
