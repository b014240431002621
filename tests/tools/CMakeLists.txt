# Plugins for the boundary tests: failing constructors, one type name registered twice.
foreach(p dup_a dup_b throwing)
  add_library(mca_test_plugin_${p} SHARED plugins/${p}.cpp)
  target_link_libraries(mca_test_plugin_${p} PRIVATE mcakit::framework)
endforeach()

add_executable(tools_tests test_mca_cli.cpp test_vision_cli.cpp test_boundary.cpp test_hostile_vision.cpp)
# (unity build: its test files define the same helper names in anonymous namespaces)
set_target_properties(tools_tests PROPERTIES UNITY_BUILD OFF)
target_link_libraries(tools_tests PRIVATE GTest::gtest_main)
target_compile_definitions(tools_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_AXIS_PART="$<TARGET_FILE:axis_part>"
                                               MCA_GRASP_PART="$<TARGET_FILE:grasp_part>" MCA_DSACON_SIM="$<TARGET_FILE:dsacon32_sim>"
                                               MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               MCA_PLUGIN_DUP_A="$<TARGET_FILE:mca_test_plugin_dup_a>"
                                               MCA_PLUGIN_DUP_B="$<TARGET_FILE:mca_test_plugin_dup_b>"
                                               MCA_PLUGIN_THROWING="$<TARGET_FILE:mca_test_plugin_throwing>")
add_dependencies(tools_tests mca axis_part grasp_part dsacon32_sim mca_test_plugin_dup_a mca_test_plugin_dup_b
                 mca_test_plugin_throwing)
gtest_discover_tests(tools_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_600})

# The libraries `mca` loads on demand, as tools/CMakeLists.txt lists them, against what they register.
add_executable(on_demand_table_tests test_on_demand_table.cpp)
target_link_libraries(on_demand_table_tests PRIVATE GTest::gtest_main mcakit::framework)
target_include_directories(on_demand_table_tests PRIVATE ${PROJECT_BINARY_DIR}/tools/generated)
mca_link_modules(on_demand_table_tests mcakit_control mcakit_gripper mcakit_sim_axis mcakit_vision mcakit_tactile mcakit_sim
                 mcakit_grasp mcakit_replay)
gtest_discover_tests(on_demand_table_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_600})

# tools/robot_sim against the robot part config/grasp_robot.yaml (two real-time runs of 10-15 s).
add_executable(robot_sim_tests test_robot_sim.cpp)
target_link_libraries(robot_sim_tests PRIVATE GTest::gtest_main)
target_compile_definitions(robot_sim_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_ROBOT_SIM="$<TARGET_FILE:robot_sim>"
                                                   MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(robot_sim_tests mca robot_sim)
gtest_discover_tests(robot_sim_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_600} LABELS threads)

# The hostile-input campaign: a few hundred `mca` children (those whose config names a vision
# module load OpenCV on demand, the others do not); its own binary for its own timeout.
add_executable(hostile_config_tests test_hostile_config.cpp)
target_link_libraries(hostile_config_tests PRIVATE GTest::gtest_main Threads::Threads)
target_compile_definitions(hostile_config_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(hostile_config_tests mca)
gtest_discover_tests(hostile_config_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_600})

# `mca stereo-match` on opencv-doc's real chessboard pairs, ground truth from chessboard
# detection (OpenCV in the test, independent of the matcher).
add_executable(stereo_real_tests test_stereo_real.cpp)
target_link_libraries(stereo_real_tests PRIVATE GTest::gtest_main opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_compile_definitions(stereo_real_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(stereo_real_tests mca)
gtest_discover_tests(stereo_real_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_600})

# The structure checker (file and function length limits) on its own fixtures.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME tools.check_structure
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_check_structure.py)
  set_tests_properties(tools.check_structure PROPERTIES TIMEOUT ${MCA_TIMEOUT_300})
  # The whole tree within the limits: fails, listing file:line, for any .cpp over 450 lines
  # or function over 80 lines under framework, modules, tools and parts.
  add_test(NAME tools.TreeWithinStructureLimits
           COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check-structure.py --root ${PROJECT_SOURCE_DIR})
  set_tests_properties(tools.TreeWithinStructureLimits PROPERTIES TIMEOUT ${MCA_TIMEOUT_300})
endif()

# The names of a running grasp part's threads (real clock, live server and recording on).
add_executable(thread_names_tests test_thread_names.cpp)
target_link_libraries(thread_names_tests PRIVATE GTest::gtest_main)
target_compile_definitions(thread_names_tests PRIVATE MCA_GRASP_PART="$<TARGET_FILE:grasp_part>"
                                                      MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(thread_names_tests grasp_part)
gtest_discover_tests(thread_names_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_180} LABELS threads RUN_SERIAL TRUE)

# `mca calibrate --capture` on GStreamer pipelines that play opencv-doc's chessboard pairs.
add_executable(calibrate_capture_tests test_calibrate_capture.cpp)
target_link_libraries(calibrate_capture_tests PRIVATE GTest::gtest_main opencv_core)
target_compile_definitions(calibrate_capture_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(calibrate_capture_tests mca)
gtest_discover_tests(calibrate_capture_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_300})

# tools/build.sh's progress lines (tools/build-progress.sh).
add_test(NAME BuildProgress.ALineEveryTenPercent COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_build_progress.sh ${PROJECT_SOURCE_DIR})
