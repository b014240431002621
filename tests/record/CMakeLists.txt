# Recording: channels, taps, the MCAP writer/reader and the Recorder, in process.
add_executable(record_tests test_record.cpp)
target_link_libraries(record_tests PRIVATE mcakit::framework mcakit::record GTest::gtest_main opencv_core opencv_imgcodecs)
mca_link_modules(record_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(record_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
