find_package(nlohmann_json 3 REQUIRED)

# The protocol layer alone (framework/live/src's private headers), without sockets.
add_executable(live_protocol_tests test_live_protocol.cpp test_live_parameters.cpp)
target_include_directories(live_protocol_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/live/src)
target_link_libraries(live_protocol_tests PRIVATE mcakit::framework mcakit::live nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(live_protocol_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120})

# The live server and its client, in process on loopback (protocol, parameters, limits, the
# hostile-input campaign).
add_executable(live_tests test_live.cpp test_live_rate.cpp test_live_wake.cpp test_live_hostile.cpp test_live_grasp.cpp)
target_link_libraries(live_tests PRIVATE mcakit::framework mcakit::live nlohmann_json::nlohmann_json GTest::gtest_main opencv_core)
mca_link_modules(live_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(live_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# Its own binary: it replaces the global operator new to count allocations.
add_executable(live_alloc_tests test_live_alloc.cpp)
target_link_libraries(live_alloc_tests PRIVATE mcakit::framework mcakit::live nlohmann_json::nlohmann_json GTest::gtest_main mca_alloc_counter opencv_core)
mca_link_modules(live_alloc_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(live_alloc_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# From the command line: mca run --live, grasp_part --live, the live: block, mca live, and
# Foxglove's own client library (tests/node, installed by tools/setup.sh) against the grasp part.
add_executable(live_cli_tests test_live_cli.cpp)
target_link_libraries(live_cli_tests PRIVATE GTest::gtest_main)
target_compile_definitions(live_cli_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_GRASP_PART="$<TARGET_FILE:grasp_part>"
                                                MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(live_cli_tests mca grasp_part)
gtest_discover_tests(live_cli_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)
