# The framework library every module and part links. Shared, so that plugins loaded with
# dlopen and the executable see one registry.
add_library(mcakit_framework SHARED
  src/blackboard.cpp
  src/builtin_boards.cpp
  src/channel.cpp
  src/command_queue.cpp
  src/config.cpp
  src/config_graph.cpp
  src/config_node.cpp
  src/config_text.cpp
  src/data_vector.cpp
  src/edge.cpp
  src/element.cpp
  src/error.cpp
  src/group.cpp
  src/loop.cpp
  src/module.cpp
  src/module_state.cpp
  src/observer.cpp
  src/parameter.cpp
  src/part.cpp
  src/part_commands.cpp
  src/part_graph.cpp
  src/part_order.cpp
  src/part_run.cpp
  src/part_summary.cpp
  src/paths.cpp
  src/registry.cpp
  src/resolve.cpp
  src/schedule.cpp
  src/stats.cpp
  src/tap_rings.cpp
  src/thread.cpp
  src/time.cpp
)
add_library(mcakit::framework ALIAS mcakit_framework)
set_target_properties(mcakit_framework PROPERTIES OUTPUT_NAME mcakit EXPORT_NAME framework
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(mcakit_framework PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# direct (not PLT) calls inside the library
target_compile_options(mcakit_framework PRIVATE -fno-semantic-interposition)
# Public: only threads. yaml-cpp is an implementation detail (no framework header names it);
# OpenCV and Boost are not used by the framework at all.
target_link_libraries(mcakit_framework
  PUBLIC Threads::Threads
  PRIVATE yaml-cpp ${CMAKE_DL_LIBS})

install(TARGETS mcakit_framework EXPORT mcakitTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/mca DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# yaml-cpp 0.7 headers trip GCC 12
set_source_files_properties(src/config.cpp src/config_graph.cpp src/config_node.cpp src/config_text.cpp
  PROPERTIES COMPILE_OPTIONS "-Wno-dangling-pointer")
if(MCAKIT_FRAMEWORK_ONLY)
  return()
endif()
# The feature libraries: each owns its config section and its dependencies.
add_subdirectory(channels)
add_subdirectory(record)
add_subdirectory(dds)
add_subdirectory(live)
