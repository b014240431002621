# Module libraries: OBJECT libraries whose objects register their types; executables link
# them with mca_link_modules() (see the top-level CMakeLists.txt).
add_subdirectory(control)
add_subdirectory(vision)
add_subdirectory(tactile)
add_subdirectory(gripper)
add_subdirectory(grasp)
add_subdirectory(sim)
add_subdirectory(replay)
