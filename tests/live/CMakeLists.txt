# The live server and its client, in process on loopback (protocol, parameters, limits, the
# hostile-input campaign).
add_executable(live_tests test_live.cpp test_live_hostile.cpp)
target_link_libraries(live_tests PRIVATE mcakit::framework mcakit::live GTest::gtest_main opencv_core)
mca_link_modules(live_tests mcakit_vision)
gtest_discover_tests(live_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
