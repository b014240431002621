# An out-of-tree part executable, as a user's project would write it: its own modules next
# to those of mcakit::vision, and the standard command line of mcakit::part_main. Built by
# tests/sdk/run_sdk_test.sh against the build tree (-Dmcakit_DIR=<build>) and an install
# (-DCMAKE_PREFIX_PATH=<prefix>).
cmake_minimum_required(VERSION 3.25)
project(sdk_vision_part LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(mcakit 0.1 REQUIRED COMPONENTS vision)

add_executable(sdk_vision_part main.cpp)
target_link_libraries(sdk_vision_part PRIVATE mcakit::vision mcakit::part_main)
# The default config sits beside the executable (mca::beside_executable in main.cpp).
configure_file(part.yaml ${CMAKE_CURRENT_BINARY_DIR}/part.yaml COPYONLY)
