# mcakit::dds: remote edges over Eclipse Cyclone DDS (mca/remote.h, mca/dds_bridge.h) and the
# `remote:` config section. Its own library, so that a plugin linking only mcakit::framework
# pulls in no DDS. With -DMCAKIT_DDS=OFF it is a stub that only says so at a `remote:` line.
option(MCAKIT_DDS "Build mcakit::dds over Cyclone DDS (Debian: cyclonedds-dev cyclonedds-tools)" ON)
if(NOT MCAKIT_DDS)
  add_library(mcakit_dds SHARED src/remote_stub.cpp)
  add_library(mcakit::dds ALIAS mcakit_dds)
  set_target_properties(mcakit_dds PROPERTIES OUTPUT_NAME mcakit_dds EXPORT_NAME dds)
  target_link_libraries(mcakit_dds PUBLIC mcakit_framework)
  install(TARGETS mcakit_dds EXPORT mcakitTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  return()
endif()
enable_language(C)
find_package(CycloneDDS REQUIRED)
# The ROS 2 message types as IDL; final extensibility = XCDR1, what ROS 2 (rmw_cyclonedds) sends.
# mcakit_msgs.idl: the records of ros/mcakit_msgs (the interface package a ROS 2 workspace builds).
idlc_generate(TARGET mcakit_ros_types FILES idl/ros_types.idl idl/mcakit_msgs.idl INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl
  DEFAULT_EXTENSIBILITY final)
mca_framework_library(dds SOURCES src/dds_bridge.cpp src/dds_listeners.cpp src/dds_publishing.cpp src/dds_qos.cpp
  src/dds_qos_events.cpp src/dds_source_time.cpp src/sha256.cpp src/type_hash.cpp src/dds_node.cpp
  src/ros_samples.cpp src/record_samples.cpp src/remote.cpp src/remote_records.cpp src/remote_section.cpp)
target_link_libraries(mcakit_dds PUBLIC mcakit_framework mcakit_channels PRIVATE CycloneDDS::ddsc $<BUILD_INTERFACE:mcakit_ros_types>)
target_compile_definitions(mcakit_dds PUBLIC MCA_HAVE_DDS=1)
