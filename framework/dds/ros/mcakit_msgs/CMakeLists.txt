# mcakit_msgs: the ROS 2 interface package of mcakit's records. Built by colcon in a ROS 2
# workspace (not by mcakit's own build, which has its own IDL of these types in
# framework/dds/idl/mcakit_msgs.idl):
#   mkdir -p ~/ws/src && ln -s $MCAKIT/framework/dds/ros/mcakit_msgs ~/ws/src/
#   cd ~/ws && colcon build --packages-select mcakit_msgs && . install/setup.bash
cmake_minimum_required(VERSION 3.8)
project(mcakit_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ImagePoint.msg"
  "msg/GraspFinger.msg"
  "msg/GraspPlan.msg"
  "msg/StereoMatch.msg"
  "msg/StereoMatches.msg"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
