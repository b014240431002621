# Module libraries: shared libraries whose objects register their types when loaded;
# each is mcakit::NAME and a find_package component (mca_module_library, top-level).
add_subdirectory(control)
add_subdirectory(vision)
add_subdirectory(tactile)
add_subdirectory(gripper)
add_subdirectory(grasp)
add_subdirectory(sim)
add_subdirectory(replay)
