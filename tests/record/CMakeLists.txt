# Recording: channels, taps, the MCAP writer/reader and the Recorder, in process.
add_executable(record_tests test_record.cpp test_tap_drain.cpp)
target_link_libraries(record_tests PRIVATE mcakit::framework mcakit::record GTest::gtest_main opencv_core opencv_imgcodecs)
mca_link_modules(record_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim mcakit_replay)
gtest_discover_tests(record_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# From the command line: mca run --record, mca mcap, Ctrl-C and kill -9 while recording, and
# the independent Node reader of tests/node (installed by tools/setup.sh).
add_executable(record_cli_tests test_record_cli.cpp)
target_link_libraries(record_cli_tests PRIVATE mcakit::record GTest::gtest_main)
target_compile_definitions(record_cli_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_AXIS_PART="$<TARGET_FILE:axis_part>"
                                                  MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(record_cli_tests mca axis_part grasp_part)
gtest_discover_tests(record_cli_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_300} LABELS threads)

# Its own binary: it replaces the global operator new to count allocations.
add_executable(record_alloc_tests test_record_alloc.cpp)
target_link_libraries(record_alloc_tests PRIVATE mcakit::framework mcakit::record GTest::gtest_main mca_alloc_counter opencv_core)
mca_link_modules(record_alloc_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(record_alloc_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_300} LABELS threads)

# Hostile recordings and record targets, each through `mca` under a memory limit and a timeout.
add_executable(record_hostile_tests test_mcap_hostile.cpp test_record_hostile.cpp)
target_include_directories(record_hostile_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(record_hostile_tests PRIVATE mcakit::record GTest::gtest_main)
target_compile_definitions(record_hostile_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(record_hostile_tests mca)
gtest_discover_tests(record_hostile_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_600})
