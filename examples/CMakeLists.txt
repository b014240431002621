# Small runnable examples (see README.md here). Each executable is a thin main around
# mca::part_main with its example's config as default; each gets ctests that run it on the
# simulated clock and check a value it computes. out_of_tree_plugin/ is not built here: it
# is a project of its own against an installed mcakit (tests/sdk/run_sdk_test.sh builds it).

# An example part: add_example_part(NAME CONFIG SOURCES... [MODULES libs...])
function(add_example_part name config)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "MODULES")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE mcakit::framework mcakit::part_main)
  target_compile_definitions(${name} PRIVATE MCA_DEFAULT_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/${config}")
  if(arg_MODULES)
    mca_link_modules(${name} ${arg_MODULES})
  endif()
endfunction()

# 1. A filter module of one's own (an OBJECT library, so that the headless test can link it too).
add_library(example_filter_module OBJECT filter_module/moving_average.cpp)
target_include_directories(example_filter_module PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/filter_module)
target_link_libraries(example_filter_module PUBLIC mcakit::framework)
add_example_part(example_filter filter_module/filter.yaml filter_module/main.cpp
                 MODULES example_filter_module mcakit_control)

# 2. A blackboard: a writer and a reader of a range scan.
add_example_part(example_blackboard blackboard/scan.yaml blackboard/main.cpp blackboard/scan_modules.cpp)

# 3. Two loops and the mailbox between them, with existing module types (sim.Axis1D lives in
#    mcakit_sim, which brings the libraries it needs itself).
add_example_part(example_two_loops two_loops/two_loops.yaml two_loops/main.cpp
                 MODULES mcakit_control mcakit_sim)

if(NOT MCA_BUILD_TESTS)
  return()
endif()

# 4. A headless GoogleTest of the filter module on the simulated clock.
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(example_headless_test headless_test/test_moving_average.cpp)
target_link_libraries(example_headless_test PRIVATE mcakit::framework GTest::gtest_main)
mca_link_modules(example_headless_test example_filter_module)
gtest_discover_tests(example_headless_test TEST_PREFIX "examples.headless." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# The runs: bounded, on the simulated clock, each checking a value the example computes.
set(run --sim-clock --duration 2s)
add_test(NAME examples.filter_module COMMAND example_filter ${run})
set_tests_properties(examples.filter_module PROPERTIES
  PASS_REGULAR_EXPRESSION "filter\\.average: in = 1\\.5, out = 1 \\(window 10\\)")
add_test(NAME examples.filter_module.window COMMAND example_filter ${run} --set filter.average.window=5)
set_tests_properties(examples.filter_module.window PROPERTIES
  PASS_REGULAR_EXPRESSION "filter\\.average: in = 1\\.5, out = 0\\.9 \\(window 5\\)")
add_test(NAME examples.filter_module.bounds COMMAND example_filter ${run} --set filter.average.window=500)
set_tests_properties(examples.filter_module.bounds PROPERTIES
  PASS_REGULAR_EXPRESSION "value 500 is above the maximum 100")

add_test(NAME examples.blackboard COMMAND example_blackboard ${run})
set_tests_properties(examples.blackboard PROPERTIES
  PASS_REGULAR_EXPRESSION "lidar\\.nearest: nearest obstacle 1\\.25 m at 39 deg \\(scan 40, 0 ms old\\)")

# check.sh runs it with --sim-clock --duration 2s and a --trace of the fast loop, and checks the trace
add_test(NAME examples.two_loops COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/two_loops/check.sh $<TARGET_FILE:example_two_loops>)
add_test(NAME examples.two_loops.graph COMMAND mca graph ${CMAKE_CURRENT_SOURCE_DIR}/two_loops/two_loops.yaml)
set_tests_properties(examples.two_loops.graph PROPERTIES
  PASS_REGULAR_EXPRESSION "n_planner_waypoints -> n_follower_trajectory \\[label=\"co->ci: target \\(mailbox plan->follow\\)\", color=red")

foreach(exe example_filter example_blackboard example_two_loops)
  add_test(NAME examples.${exe}.help COMMAND ${exe} --help)
  set_tests_properties(examples.${exe}.help PROPERTIES PASS_REGULAR_EXPRESSION "Usage: ${exe} \\[CONFIG\\]")
endforeach()
