# Remote edges over Cyclone DDS (mcakit::dds). Loopback only (config/dds/loopback.xml); every
# test has a DDS domain id of its own so that ctest -j runs them side by side.
enable_language(C)
find_package(CycloneDDS REQUIRED)

# The wire test's own std_msgs types, generated from its own IDL (one file per message, as in
# a ROS 2 install): independent of framework/dds.
idlc_generate(TARGET dds_test_ros_types
  FILES idl/MultiArrayDimension.idl idl/MultiArrayLayout.idl idl/Float64MultiArray.idl idl/Time.idl idl/Header.idl
        idl/JointState.idl idl/Image.idl idl/ParticipantEntitiesInfo.idl idl/Point.idl idl/Clock.idl
        idl/ImagePoint.idl idl/GraspFinger.idl idl/GraspPlan.idl idl/StereoMatch.idl idl/StereoMatches.idl
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl DEFAULT_EXTENSIBILITY final)
# Their type descriptors under names of their own: a test that links them beside mcakit::dds
# (which exports descriptors of the same ROS 2 types) then has one definition of each symbol,
# not two (an ODR violation to ASan). The DDS type names inside are unchanged.
foreach(desc std_msgs_msg_dds__Float64MultiArray__desc std_msgs_msg_dds__Header__desc sensor_msgs_msg_dds__Image__desc
             sensor_msgs_msg_dds__JointState__desc std_msgs_msg_dds__MultiArrayDimension__desc
             std_msgs_msg_dds__MultiArrayLayout__desc builtin_interfaces_msg_dds__Time__desc
             rmw_dds_common_msg_dds__Gid__desc rmw_dds_common_msg_dds__NodeEntitiesInfo__desc
             rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc geometry_msgs_msg_dds__Point__desc
             rosgraph_msgs_msg_dds__Clock__desc mcakit_msgs_msg_dds__ImagePoint__desc mcakit_msgs_msg_dds__GraspFinger__desc
             mcakit_msgs_msg_dds__GraspPlan__desc mcakit_msgs_msg_dds__StereoMatch__desc mcakit_msgs_msg_dds__StereoMatches__desc)
  target_compile_definitions(dds_test_ros_types INTERFACE ${desc}=wire_${desc})
endforeach()
add_executable(dds_wire_tests test_dds_wire.cpp)
target_link_libraries(dds_wire_tests PRIVATE GTest::gtest_main CycloneDDS::ddsc dds_test_ros_types)
target_compile_definitions(dds_wire_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>")
add_dependencies(dds_wire_tests mca)
gtest_discover_tests(dds_wire_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# The core side (no DDS): config diagnostics, the subscription module under the simulated clock.
add_executable(remote_tests test_remote.cpp test_remote_records.cpp)
# (unity build: its test files define the same helper names in anonymous namespaces)
set_target_properties(remote_tests PROPERTIES UNITY_BUILD OFF)
target_link_libraries(remote_tests PRIVATE mcakit::framework mcakit::dds GTest::gtest_main)
mca_link_modules(remote_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(remote_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# mcakit::dds in one process, with the allocation counter (its own binary: it replaces operator new).
add_executable(dds_bridge_tests test_dds_bridge.cpp)
# Its bare Cyclone writer uses the wire tests' own types (the same ROS 2 messages as the bridge's).
target_link_libraries(dds_bridge_tests PRIVATE mcakit::dds GTest::gtest_main mca_alloc_counter CycloneDDS::ddsc dds_test_ros_types)
mca_link_modules(dds_bridge_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(dds_bridge_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# The grasp system as a vision part and a hand part (config/vision_part.yaml, hand_part.yaml),
# against the one-process grasp part; about 25 s, most of it the vision part's start-up.
add_executable(grasp_distributed_tests test_grasp_distributed.cpp)
target_link_libraries(grasp_distributed_tests PRIVATE GTest::gtest_main CycloneDDS::ddsc dds_test_ros_types)
target_compile_definitions(grasp_distributed_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>" MCA_GRASP_PART="$<TARGET_FILE:grasp_part>")
add_dependencies(grasp_distributed_tests mca grasp_part)
gtest_discover_tests(grasp_distributed_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_180} LABELS threads)

# mca launch: launch-file diagnostics, the supervisor with small parts and shell commands, and
# config/grasp_distributed.yaml for real on DDS domain 71 (about a minute: the vision part's start).
add_executable(launch_tests test_launch.cpp test_launch_hostile.cpp)
# (unity build: its test files define the same helper names in anonymous namespaces)
set_target_properties(launch_tests PROPERTIES UNITY_BUILD OFF)
target_link_libraries(launch_tests PRIVATE GTest::gtest_main CycloneDDS::ddsc dds_test_ros_types)
target_compile_definitions(launch_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>")
add_dependencies(launch_tests mca)
gtest_discover_tests(launch_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_240} LABELS threads)

# QoS and domain as a ROS 2 user meets them (bare Cyclone writers and readers with ROS 2's profiles).
add_executable(dds_qos_tests test_dds_qos.cpp)
target_link_libraries(dds_qos_tests PRIVATE mcakit::dds GTest::gtest_main CycloneDDS::ddsc dds_test_ros_types)
mca_link_modules(dds_qos_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(dds_qos_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# Staleness and liveness by the sample's source time; a publishing part stopped with SIGSTOP.
add_executable(dds_staleness_tests test_dds_staleness.cpp)
target_link_libraries(dds_staleness_tests PRIVATE mcakit::dds GTest::gtest_main CycloneDDS::ddsc dds_test_ros_types)
mca_link_modules(dds_staleness_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
add_executable(dds_stop_publisher stop_publisher.cpp)
target_link_libraries(dds_stop_publisher PRIVATE CycloneDDS::ddsc dds_test_ros_types)
target_compile_definitions(dds_staleness_tests PRIVATE STOP_PUBLISHER="$<TARGET_FILE:dds_stop_publisher>")
add_dependencies(dds_staleness_tests dds_stop_publisher)
gtest_discover_tests(dds_staleness_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# Images with padded rows and big-endian data from a bare Cyclone writer.
add_executable(dds_image_tests test_dds_image.cpp)
target_link_libraries(dds_image_tests PRIVATE mcakit::dds GTest::gtest_main CycloneDDS::ddsc dds_test_ros_types)
mca_link_modules(dds_image_tests mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim)
gtest_discover_tests(dds_image_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# SHA-256 (FIPS vectors) and ROS 2 type hashes (its sources compiled in: they are private to mcakit::dds).
add_executable(type_hash_tests test_type_hash.cpp ${PROJECT_SOURCE_DIR}/framework/dds/src/sha256.cpp
  ${PROJECT_SOURCE_DIR}/framework/dds/src/type_hash.cpp)
target_include_directories(type_hash_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/dds/src)
target_link_libraries(type_hash_tests PRIVATE mcakit::dds GTest::gtest_main CycloneDDS::ddsc)
mca_link_modules(type_hash_tests mcakit_tactile)
gtest_discover_tests(type_hash_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120})

# The part as a ROS 2 node on ros_discovery_info, read with this test's own IDL.
add_executable(dds_node_tests test_dds_node.cpp)
target_link_libraries(dds_node_tests PRIVATE mcakit::dds GTest::gtest_main CycloneDDS::ddsc dds_test_ros_types)
mca_link_modules(dds_node_tests mcakit_tactile)
gtest_discover_tests(dds_node_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120} LABELS threads)

# The mcakit_msgs records as a ROS 2 node sees them: an independent client (this test's own IDL
# of framework/dds/ros/mcakit_msgs, over libddsc) reads /grasp/plan and /vision/matches from a
# vision part, and /clock with stamps in virtual time from a part on the simulated clock.
# (The type hashes' sources compiled in, to compare the endpoints' hashes with them.)
add_executable(dds_records_tests test_dds_records.cpp test_dds_clock.cpp ${PROJECT_SOURCE_DIR}/framework/dds/src/sha256.cpp
  ${PROJECT_SOURCE_DIR}/framework/dds/src/type_hash.cpp)
target_include_directories(dds_records_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/dds/src)
# (unity build: test_dds_clock.cpp defines the same helper names as test_dds_records.cpp)
set_source_files_properties(test_dds_clock.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(dds_records_tests PRIVATE GTest::gtest_main CycloneDDS::ddsc dds_test_ros_types)
target_compile_definitions(dds_records_tests PRIVATE MCA_TOOL="$<TARGET_FILE:mca>")
add_dependencies(dds_records_tests mca)
gtest_discover_tests(dds_records_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_180} LABELS threads)

# The records' flat layout through their messages, both ways (record_samples.cpp compiled in
# with framework/dds's own IDL types: nothing else of mcakit::dds, so one definition of each).
add_executable(record_samples_tests test_record_samples.cpp ${PROJECT_SOURCE_DIR}/framework/dds/src/record_samples.cpp
  ${PROJECT_SOURCE_DIR}/framework/dds/src/ros_samples.cpp)
target_include_directories(record_samples_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/dds/src ${PROJECT_SOURCE_DIR}/framework/dds/include)
target_link_libraries(record_samples_tests PRIVATE mcakit::framework GTest::gtest_main CycloneDDS::ddsc mcakit_ros_types)
gtest_discover_tests(record_samples_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_120})
