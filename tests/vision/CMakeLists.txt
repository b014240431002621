add_executable(vision_tests test_stereo_rig.cpp test_scene.cpp test_features_planner.cpp test_matcher.cpp test_matcher_band.cpp test_vision_part.cpp test_input_limits.cpp test_file_storage.cpp test_overlay_output.cpp
  test_image_codec.cpp test_affine_refiner.cpp)
# (unity build: test_input_limits.cpp defines the same helper names as test_vision_part.cpp)
set_source_files_properties(test_input_limits.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(vision_tests PRIVATE mcakit::framework GTest::gtest_main)
mca_link_modules(vision_tests mcakit_vision mcakit_sim mcakit_control mcakit_tactile mcakit_grasp)
target_compile_definitions(vision_tests PRIVATE MCA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MCA_TOOL="$<TARGET_FILE:mca>")
add_dependencies(vision_tests mca)
gtest_discover_tests(vision_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_300} LABELS threads)

add_executable(vision_alloc_tests test_vision_alloc.cpp)
target_link_libraries(vision_alloc_tests PRIVATE mcakit::framework GTest::gtest_main mca_alloc_counter)
mca_link_modules(vision_alloc_tests mcakit_vision mcakit_sim mcakit_control mcakit_tactile mcakit_grasp)
gtest_discover_tests(vision_alloc_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_300})

add_executable(camera_tests test_camera.cpp test_camera_stereo.cpp)
target_link_libraries(camera_tests PRIVATE mcakit::framework GTest::gtest_main mca_alloc_counter)
mca_link_modules(camera_tests mcakit_vision)
gtest_discover_tests(camera_tests DISCOVERY_TIMEOUT ${MCA_TIMEOUT_60} PROPERTIES TIMEOUT ${MCA_TIMEOUT_300} LABELS threads)
