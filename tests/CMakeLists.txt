find_package(GTest REQUIRED)
include(GoogleTest)
# Tests find the tree's configs and data through support/source_path.h.
add_compile_definitions(MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include_directories(${CMAKE_CURRENT_SOURCE_DIR})
add_subdirectory(support)
add_subdirectory(framework)
add_subdirectory(tools)
add_subdirectory(vision)
add_subdirectory(tactile)
add_subdirectory(gripper)
add_subdirectory(grasp)
add_subdirectory(record)
if(TARGET mcakit::dds)
  add_subdirectory(dds)
endif()
add_subdirectory(live)
if(NOT MCA_FUZZ)  # with MCA_FUZZ=ON the top level adds the fuzzers themselves
  add_subdirectory(fuzz)
endif()
if(MCA_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The installed SDK: an out-of-tree module library with find_package(mcakit), loaded with plugins:
add_test(NAME sdk.OutOfTreePluginBuildsAndRuns
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sdk/run_sdk_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${MCA_SANITIZE}")
set_tests_properties(sdk.OutOfTreePluginBuildsAndRuns PROPERTIES TIMEOUT 300)

# The generated module reference is checked in and must be current.
add_test(NAME docs.ModuleReferenceIsCurrent
         COMMAND ${CMAKE_COMMAND} -DMCA=$<TARGET_FILE:mca> -DDOC=${PROJECT_SOURCE_DIR}/docs/modules.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_module_reference.cmake)
add_test(NAME docs.ReadmeModuleExample
         COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
                 -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/filter_module/moving_average.h
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_example.cmake)
