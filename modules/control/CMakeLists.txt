mca_module_library(control pid.cpp trajectory.cpp waypoints.cpp)
target_link_libraries(mcakit_control PUBLIC mcakit::framework)
