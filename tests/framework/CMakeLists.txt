# The core's own tests: nothing but the framework (they build with MCAKIT_FRAMEWORK_ONLY too).
add_executable(framework_core_tests test_basics.cpp test_elements.cpp test_sections.cpp test_tap_rings.cpp test_status.cpp
  test_runner.cpp test_say.cpp)
target_link_libraries(framework_core_tests PRIVATE mcakit::framework GTest::gtest_main)
gtest_discover_tests(framework_core_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# Bounds checks as Debug and sanitizer builds have them, in a Release build too.
add_executable(framework_bounds_tests test_bounds.cpp)
target_link_libraries(framework_bounds_tests PRIVATE mcakit::framework GTest::gtest_main)
target_compile_definitions(framework_bounds_tests PRIVATE MCA_BOUNDS_CHECK=1)
gtest_discover_tests(framework_bounds_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120})
# The core knows no protocol (no Foxglove, ROS 2, DDS word in framework/src, framework/include);
# the checker itself must find the words in a fixture.
add_test(NAME framework.CoreNamesNoProtocol
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_core_words.sh ${PROJECT_SOURCE_DIR}/framework/src ${PROJECT_SOURCE_DIR}/framework/include)
add_test(NAME framework.CoreWordCheckFindsAWord
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_core_words.sh ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/protocol_words)
set_tests_properties(framework.CoreWordCheckFindsAWord PROPERTIES PASS_REGULAR_EXPRESSION "protocol words in the core:.*bad.cpp:1:")
if(MCAKIT_FRAMEWORK_ONLY)
  return()
endif()

add_executable(framework_tests test_scheduler.cpp test_config.cpp test_config_limits.cpp test_module_types.cpp test_phases.cpp)
target_link_libraries(framework_tests PRIVATE mcakit::framework GTest::gtest_main opencv_core)
target_include_directories(framework_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/src)  # internal headers
mca_link_modules(framework_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(framework_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

add_library(mca_test_plugin_faulting SHARED plugins/faulting.cpp)
target_link_libraries(mca_test_plugin_faulting PRIVATE mcakit::framework)

add_executable(framework_realtime_tests test_realtime.cpp test_threads.cpp)
target_link_libraries(framework_realtime_tests PRIVATE mcakit::framework GTest::gtest_main opencv_core)
target_compile_definitions(framework_realtime_tests PRIVATE MCA_AXIS_PART="$<TARGET_FILE:axis_part>"
                                                         MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                         MCA_FAULTING_PLUGIN="$<TARGET_FILE:mca_test_plugin_faulting>")
add_dependencies(framework_realtime_tests axis_part mca_test_plugin_faulting)
gtest_discover_tests(framework_realtime_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads RUN_SERIAL TRUE)

# Its own binary: it replaces the global operator new to count allocations.
add_executable(framework_alloc_tests test_alloc.cpp)
target_link_libraries(framework_alloc_tests PRIVATE mcakit::framework GTest::gtest_main mca_alloc_counter opencv_core)
mca_link_modules(framework_alloc_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(framework_alloc_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

