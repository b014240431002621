mca_module_library(sim axis_plant.cpp stereo_scene.cpp scene_spec.cpp stereo_scene_module.cpp gripper.cpp contact_model.cpp robot_grasp.cpp)
target_link_libraries(mcakit_sim PUBLIC mcakit::framework mcakit_vision mcakit_tactile PRIVATE yaml-cpp)
set_source_files_properties(stereo_scene.cpp PROPERTIES COMPILE_OPTIONS "-Wno-dangling-pointer")
