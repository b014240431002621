# Part executables: thin mains that link the module libraries and default to a config.
add_executable(axis_part axis_part.cpp)
target_link_libraries(axis_part PRIVATE mcakit::framework)
mca_link_modules(axis_part mcakit_control mcakit_vision mcakit_sim)
install(TARGETS axis_part RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
