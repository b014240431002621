find_package(GTest REQUIRED)
include(GoogleTest)
# Tests find the tree's configs and data through support/source_path.h.
add_compile_definitions(MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include_directories(${CMAKE_CURRENT_SOURCE_DIR})
# Sanitizers slow the code under test down (ThreadSanitizer most) and enlarge its memory:
# ctest's time bounds (MCA_TIMEOUT_<seconds>), the tests' own deadlines and the memory limits
# of children scale by this factor (support/slowdown.h); what the tests assert does not.
if(MCA_SANITIZE STREQUAL "thread")
  set(MCA_SANITIZER_SLOWDOWN 6)
elseif(NOT MCA_SANITIZE STREQUAL "")
  set(MCA_SANITIZER_SLOWDOWN 2)
else()
  set(MCA_SANITIZER_SLOWDOWN 1)
endif()
add_compile_definitions(MCA_SANITIZER_SLOWDOWN=${MCA_SANITIZER_SLOWDOWN})
foreach(seconds 60 120 180 240 300 600 900)
  math(EXPR MCA_TIMEOUT_${seconds} "${seconds} * ${MCA_SANITIZER_SLOWDOWN}")
endforeach()
# Label `threads`: the test binaries that start threads or threaded children (real-clock loops,
# the live server, the recorder, DDS, launch, device drivers and their simulators, the grasp
# parts); CI runs them under ThreadSanitizer (tools/run-tests-tsan.sh -L threads).
add_subdirectory(support)
add_subdirectory(framework)
if(MCAKIT_FRAMEWORK_ONLY)
  return()
endif()
add_subdirectory(tools)
add_subdirectory(vision)
add_subdirectory(tactile)
add_subdirectory(gripper)
add_subdirectory(robot)
add_subdirectory(grasp)
add_subdirectory(record)
if(MCAKIT_DDS)
  add_subdirectory(dds)
endif()
add_subdirectory(live)
if(NOT MCA_FUZZ)  # with MCA_FUZZ=ON the top level adds the fuzzers themselves
  add_subdirectory(fuzz)
endif()
# How the benchmarks judge a line (tests/bench/judgement.h), on synthetic samples: built with
# the suite even when the benchmarks are not.
add_executable(bench_judgement_tests bench/test_judgement.cpp)
target_link_libraries(bench_judgement_tests PRIVATE GTest::gtest_main)
gtest_discover_tests(bench_judgement_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_60})
if(MCA_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The SDK: an out-of-tree module library (find_package(mcakit), loaded with plugins:) and an
# out-of-tree part on mcakit::vision and mcakit::part_main, against the build tree and an
# install; no installed file names the source or build tree (tests/sdk/run_sdk_test.sh).
add_test(NAME sdk.OutOfTreePluginBuildsAndRuns
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sdk/run_sdk_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${MCA_SANITIZE}")
set_tests_properties(sdk.OutOfTreePluginBuildsAndRuns PROPERTIES TIMEOUT ${MCA_TIMEOUT_300})

# The generated module reference is checked in and must be current.
add_test(NAME docs.ModuleReferenceIsCurrent
         COMMAND ${CMAKE_COMMAND} -DMCA=$<TARGET_FILE:mca> -DDOC=${PROJECT_SOURCE_DIR}/docs/modules.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_module_reference.cmake)
add_test(NAME docs.ReadmeModuleExample
         COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
                 -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/filter_module/moving_average.h
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_example.cmake)
add_test(NAME docs.WritingModulesExample
         COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/docs/writing-modules.md
                 -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/filter_module/moving_average.h
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_example.cmake)

# The shell blocks of README.md and docs/*.md marked `<!-- runnable -->` run against this build
# tree, each bounded in time (check_doc_blocks.cmake), one test per page that has such blocks.
file(GLOB doc_pages CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
foreach(page ${PROJECT_SOURCE_DIR}/README.md ${doc_pages})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${page})
  file(STRINGS ${page} marks REGEX "^<!-- runnable -->")
  if(NOT marks)
    continue()
  endif()
  get_filename_component(name ${page} NAME_WE)
  add_test(NAME docs.runnable.${name}
           COMMAND ${CMAKE_COMMAND} -DDOC=${page} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${CMAKE_BINARY_DIR}
                   -DTIMEOUT=120 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_blocks.cmake)
  set_tests_properties(docs.runnable.${name} PROPERTIES TIMEOUT ${MCA_TIMEOUT_900})
endforeach()
# The checker can fail: a page whose block does not print what the page shows.
add_test(NAME docs.runnable.CheckerCatchesWrongOutput
         COMMAND ${CMAKE_COMMAND} -DDOC=${CMAKE_CURRENT_SOURCE_DIR}/check_doc_blocks_wrong.md
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${CMAKE_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_blocks.cmake)
set_tests_properties(docs.runnable.CheckerCatchesWrongOutput PROPERTIES
  PASS_REGULAR_EXPRESSION "output[ \n]+lacks[ \n]+the[ \n]+line[ \n]+shown")
