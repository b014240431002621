add_executable(tools_tests test_mca_cli.cpp test_vision_cli.cpp)
target_link_libraries(tools_tests PRIVATE GTest::gtest_main)
target_compile_definitions(tools_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_AXIS_PART="$<TARGET_FILE:axis_part>"
                                               MCA_GRASP_PART="$<TARGET_FILE:grasp_part>" MCA_DSACON_SIM="$<TARGET_FILE:dsacon32_sim>"
                                               MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(tools_tests mca axis_part grasp_part dsacon32_sim)
gtest_discover_tests(tools_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
