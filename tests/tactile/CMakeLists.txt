add_executable(tactile_tests test_moments.cpp)
target_link_libraries(tactile_tests PRIVATE mcakit::framework GTest::gtest_main)
mca_link_modules(tactile_tests mcakit_tactile)
gtest_discover_tests(tactile_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
