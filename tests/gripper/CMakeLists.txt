add_executable(gripper_tests test_wsg50_protocol.cpp test_wsg50_sim.cpp test_wsg50_driver.cpp)
target_link_libraries(gripper_tests PRIVATE mcakit::framework GTest::gtest_main)
mca_link_modules(gripper_tests mcakit_gripper)
target_compile_definitions(gripper_tests PRIVATE MCA_WSG50_SIM="$<TARGET_FILE:wsg50_sim>")
add_dependencies(gripper_tests wsg50_sim)
gtest_discover_tests(gripper_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads RUN_SERIAL TRUE)

# sense() and control() of gripper.Wsg50 allocate nothing (own binary: it replaces operator new).
add_executable(gripper_alloc_tests test_wsg50_alloc.cpp)
target_link_libraries(gripper_alloc_tests PRIVATE mcakit::framework GTest::gtest_main mca_alloc_counter)
mca_link_modules(gripper_alloc_tests mcakit_gripper)
gtest_discover_tests(gripper_alloc_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads RUN_SERIAL TRUE)
