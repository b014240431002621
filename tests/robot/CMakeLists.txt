# The robot part (config/grasp_robot.yaml) with all its real drivers against tools/robot_sim:
# its loops allocate nothing (own binary: it replaces operator new).
add_executable(robot_alloc_tests test_robot_alloc.cpp)
target_link_libraries(robot_alloc_tests PRIVATE mcakit::framework GTest::gtest_main mca_alloc_counter)
mca_link_modules(robot_alloc_tests mcakit_vision mcakit_tactile mcakit_gripper mcakit_grasp)
target_compile_definitions(robot_alloc_tests PRIVATE MCA_ROBOT_SIM="$<TARGET_FILE:robot_sim>")
add_dependencies(robot_alloc_tests robot_sim)
gtest_discover_tests(robot_alloc_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_300} LABELS threads RUN_SERIAL TRUE)
