add_library(mcakit_control OBJECT pid.cpp trajectory.cpp waypoints.cpp)
target_include_directories(mcakit_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mcakit_control PUBLIC mcakit::framework)
