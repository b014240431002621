cmake_minimum_required(VERSION 3.25)
project(mcakit VERSION 0.1.0 LANGUAGES CXX)

# One build for the framework, the module libraries, parts, tools and tests.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MCA_BUILD_TESTS "Build the GoogleTest suite" ON)
# The core library and its own tests only: needs a C++17 compiler, yaml-cpp and GoogleTest,
# none of the feature or module libraries' dependencies (tools/check-framework-alone.sh).
option(MCAKIT_FRAMEWORK_ONLY "Build only the core library (mcakit::framework) and its tests" OFF)
option(MCA_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" ON)
# The `mcakit` Python package (python/, pybind11): off by itself, saying why, when pybind11 or
# the interpreter's headers or numpy are missing (tools/setup.sh installs them).
option(MCAKIT_PYTHON "Build the mcakit Python package (pybind11)" ON)
set(MCA_SANITIZE "" CACHE STRING "Sanitizer build: '', 'address' (address+undefined) or 'thread'")

# libFuzzer targets of tests/fuzz (tools/run-fuzz.sh): needs CMAKE_CXX_COMPILER=clang++ and a
# build folder of its own (build-fuzz/); everything is compiled with coverage, address and
# undefined behaviour sanitizers. The normal build compiles the same targets as replay tests.
option(MCA_FUZZ "Build the libFuzzer targets of tests/fuzz (clang++ only)" OFF)
option(MCA_BOUNDS_CHECK "Check data vector and element block indices (always on without NDEBUG)" OFF)
# Unity build: each target's sources compiled in batches of 8 per translation unit, so that the
# headers they share (the framework's, GoogleTest, OpenCV, Eigen, Boost) are parsed once per
# batch: a fresh build of everything takes about half the time (Release on 2 CPUs here: 10.7
# min -> 5.6 min), which is what keeps CI's three builds within its time. A source that must
# stay alone (names that collide in anonymous namespaces) sets SKIP_UNITY_BUILD_INCLUSION; a
# developer's incremental builds may prefer -DMCA_UNITY_BUILD=OFF (one file, one compile).
option(MCA_UNITY_BUILD "Compile each target's sources in batches (CMake unity build)" ON)
if(MCA_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# Source and build paths in __FILE__ (CV_Assert, assert) and debug info are written relative,
# so that an installed library does not carry the checkout it was built in.
add_compile_options("-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=" "-ffile-prefix-map=${PROJECT_BINARY_DIR}/=")
if(MCA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MCA_FUZZ=ON needs clang++ (-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(NOT MCA_SANITIZE STREQUAL "")
    message(FATAL_ERROR "MCA_FUZZ=ON brings its own sanitizers; leave MCA_SANITIZE empty")
  endif()
  add_compile_options(-g -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MCA_BOUNDS_CHECK OR MCA_FUZZ OR NOT MCA_SANITIZE STREQUAL "")
  add_compile_definitions(MCA_BOUNDS_CHECK=1)
endif()
# Sanitizer builds compile at -O1 with line tables (after the build type's -O3, so it wins):
# what the sanitizers' own documentation advises, readable stacks, and half the compile time
# of -O3 (Boost.Beast's session.cpp under ASan+UBSan: 216 s against 419 s), which is what
# lets CI run both sanitizer suites.
set(MCA_SANITIZE_OPT "-O1 -g1" CACHE STRING "Optimisation and debug flags of a sanitizer build")
if(NOT MCA_SANITIZE STREQUAL "")
  separate_arguments(mca_sanitize_opt UNIX_COMMAND "${MCA_SANITIZE_OPT}")
  add_compile_options(${mca_sanitize_opt})
endif()
if(MCA_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
elseif(MCA_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT MCA_SANITIZE STREQUAL "")
  message(FATAL_ERROR "MCA_SANITIZE must be '', 'address' or 'thread', not '${MCA_SANITIZE}'")
endif()

find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
include(GNUInstallDirs)
include(${PROJECT_SOURCE_DIR}/cmake/McakitLibrary.cmake)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
# Where the config data is installed, and the same path relative to the executables
# (installed parts find their default config through it: no absolute path is built in).
set(MCA_CONFIG_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/mcakit/config)
file(RELATIVE_PATH MCA_CONFIG_FROM_BINDIR /${CMAKE_INSTALL_BINDIR} /${MCA_CONFIG_INSTALL_DIR})
if(MCAKIT_FRAMEWORK_ONLY)
  add_subdirectory(framework)
  if(MCA_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
  return()
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)

# Module libraries are shared libraries whose static initialisers register their module
# types with the registry when the library is loaded. A part often names no symbol of a
# module library (it only lists the types in its config), so every consumer links them with
# --no-as-needed (carried by the exported targets too): the library stays a DT_NEEDED entry
# and is loaded. mca_link_modules(target libs...) links module libraries to an executable.
function(mca_link_modules target)
  target_link_libraries(${target} PRIVATE ${ARGN})
endfunction()

add_subdirectory(framework)
add_subdirectory(modules)
add_subdirectory(tools)
add_subdirectory(parts)

if(MCA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MCA_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
# After tests/: the examples' own tests need testing enabled (the examples build without it).
add_subdirectory(examples)
# The Python package, its pytest suite (tests/python) and examples (examples/python).
include(cmake/McakitPython.cmake)
if(MCAKIT_PYTHON)
  add_subdirectory(python)
endif()

# The CMake package: find_package(mcakit [COMPONENTS vision ...]). The same config file
# serves the install (lib/cmake/mcakit) and the build tree (-Dmcakit_DIR=<build>): it only
# includes the targets files next to it.
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/mcakitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mcakitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcakit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mcakitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mcakitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/mcakitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcakit)
install(EXPORT mcakitTargets NAMESPACE mcakit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mcakit)
export(EXPORT mcakitTargets NAMESPACE mcakit:: FILE ${PROJECT_BINARY_DIR}/mcakitTargets.cmake)
# The config data (parts' default configs, scenes, calibrations) under share/mcakit/config.
install(DIRECTORY config/ DESTINATION ${MCA_CONFIG_INSTALL_DIR})
