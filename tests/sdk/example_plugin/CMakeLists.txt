# An out-of-tree module library built against the installed mcakit SDK.
cmake_minimum_required(VERSION 3.25)
project(example_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(mcakit 0.1 REQUIRED)
add_library(example_plugin SHARED scale.cpp)
target_link_libraries(example_plugin PRIVATE mcakit::framework)
