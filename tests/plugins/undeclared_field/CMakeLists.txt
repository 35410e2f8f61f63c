# A plugin that breaks the field contract on purpose (tests/external_plugin.sh): built out of tree
# against the build tree's package config, like examples/toy_plugin.
cmake_minimum_required(VERSION 3.20)
project(undeclared_field LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Meniscus REQUIRED)
add_library(undeclared_field MODULE undeclared_field.cpp)
target_link_libraries(undeclared_field PRIVATE meniscus::core)
