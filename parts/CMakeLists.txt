# Part executables: thin mains that link the module libraries and default to a config.
set(MCA_ALL_MODULES mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim mcakit_replay mcakit_gripper)
# A part's default config is found relative to the executable: bin/../share/mcakit/config
# when installed, and the same relative path from this build folder, where a link to the
# source tree's config/ stands in for the installed copy.
get_filename_component(MCA_BUILD_CONFIG_LINK ${CMAKE_CURRENT_BINARY_DIR}/${MCA_CONFIG_FROM_BINDIR} ABSOLUTE)
get_filename_component(parent ${MCA_BUILD_CONFIG_LINK} DIRECTORY)
file(MAKE_DIRECTORY ${parent})
if(NOT IS_SYMLINK ${MCA_BUILD_CONFIG_LINK})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/config ${MCA_BUILD_CONFIG_LINK} SYMBOLIC)
endif()
foreach(part axis_part grasp_part)
  add_executable(${part} ${part}.cpp)
  target_link_libraries(${part} PRIVATE mcakit::framework mcakit::part_main)
  target_compile_definitions(${part} PRIVATE MCA_DEFAULT_CONFIG="${MCA_CONFIG_FROM_BINDIR}/${part}.yaml")
  mca_link_modules(${part} ${MCA_ALL_MODULES})
endforeach()
install(TARGETS axis_part grasp_part RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
