# Part executables: thin mains that link the module libraries and default to a config.
set(MCA_ALL_MODULES mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim mcakit_replay mcakit_gripper)
# A part's default config is its file in this source tree (the part executables belong to
# the tree; the installed library never refers to it).
add_executable(axis_part axis_part.cpp)
target_link_libraries(axis_part PRIVATE mcakit::framework mcakit::part_main)
target_compile_definitions(axis_part PRIVATE MCA_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/config/axis_part.yaml")
mca_link_modules(axis_part ${MCA_ALL_MODULES})
add_executable(grasp_part grasp_part.cpp)
target_link_libraries(grasp_part PRIVATE mcakit::framework mcakit::part_main)
target_compile_definitions(grasp_part PRIVATE MCA_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/config/grasp_part.yaml")
mca_link_modules(grasp_part ${MCA_ALL_MODULES})
install(TARGETS axis_part grasp_part RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
