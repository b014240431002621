# The command line of part executables and `mca run` (mca/part_main.h): its own shared
# library, so that the framework library needs no Boost and neither does a user's part.
add_library(mcakit_part_main SHARED part_main.cpp beside_executable.cpp)
add_library(mcakit::part_main ALIAS mcakit_part_main)
set_target_properties(mcakit_part_main PROPERTIES EXPORT_NAME part_main
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(mcakit_part_main PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# mcakit::dds is linked in any build: without Cyclone DDS it is the stub that refuses `remote:`.
target_link_libraries(mcakit_part_main PUBLIC mcakit::framework PRIVATE mcakit::record mcakit::live mcakit::dds Boost::program_options)
if(MCAKIT_DDS)
  target_compile_definitions(mcakit_part_main PRIVATE MCA_HAVE_DDS=1)
endif()
install(TARGETS mcakit_part_main EXPORT mcakitTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES include/mca/part_main.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mca)
