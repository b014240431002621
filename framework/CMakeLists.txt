# The framework library every module and part links. Shared, so that plugins loaded with
# dlopen and the executable see one registry.
mca_framework_library(framework OUTPUT_NAME mcakit SOURCES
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
  src/on_demand.cpp
  src/output_files.cpp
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
  src/say.cpp
  src/schedule.cpp
  src/stats.cpp
  src/tap_rings.cpp
  src/thread.cpp
  src/time.cpp
)
# direct (not PLT) calls inside the library
target_compile_options(mcakit_framework PRIVATE -fno-semantic-interposition)
# Public: only threads. yaml-cpp is an implementation detail (no framework header names it);
# OpenCV and Boost are not used by the framework at all.
target_link_libraries(mcakit_framework
  PUBLIC Threads::Threads
  PRIVATE yaml-cpp ${CMAKE_DL_LIBS})

# Headers the project's own libraries and tools share with the core but do not install
# (internal/mca/internal/): they name yaml-cpp, which no installed header does.
add_library(mcakit_internal INTERFACE)
target_include_directories(mcakit_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_link_libraries(mcakit_internal INTERFACE yaml-cpp)
target_link_libraries(mcakit_framework PRIVATE mcakit_internal)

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
