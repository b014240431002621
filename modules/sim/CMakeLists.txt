# sim.Axis1D needs neither OpenCV nor the vision and tactile libraries: it is a library of its
# own, so that a part of control modules and the axis (config/axis_part.yaml) loads without the
# vision stack. mcakit::sim carries it (PUBLIC), in the same export set and find_package
# component; its header is installed with the others (include/mcakit/sim/axis_plant.h).
mca_add_shared_library(sim_axis axis_plant.cpp)
target_include_directories(mcakit_sim_axis PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/modules>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mcakit>)
target_link_options(mcakit_sim_axis INTERFACE "LINKER:--no-as-needed")
target_link_libraries(mcakit_sim_axis PUBLIC mcakit::framework)
mca_install_library(mcakit_sim_axis mcakit_simTargets)

mca_module_library(sim stereo_scene.cpp scene_spec.cpp stereo_scene_module.cpp gripper.cpp contact_model.cpp robot_grasp.cpp)
target_link_libraries(mcakit_sim PUBLIC mcakit::framework mcakit_sim_axis mcakit_vision mcakit_tactile PRIVATE yaml-cpp)
set_source_files_properties(stereo_scene.cpp PROPERTIES COMPILE_OPTIONS "-Wno-dangling-pointer")
