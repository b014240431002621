# An out-of-tree module library: a project of its own that uses an installed mcakit, as a
# user's project would. It is not part of the mcakit build; build it against an install:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/opt/mcakit && cmake --build build
cmake_minimum_required(VERSION 3.25)
project(example_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

# The installed package: its target mcakit::framework carries the headers and libmcakit.so.
find_package(mcakit 0.1 REQUIRED)

# A shared library, loaded by a part at run time (`plugins:` in the config); loading it
# runs its MCA_REGISTER_MODULE lines, which add its types to the registry.
add_library(example_plugin SHARED scale.cpp)
target_link_libraries(example_plugin PRIVATE mcakit::framework)
