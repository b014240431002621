add_library(mcakit_gripper OBJECT wsg50_protocol.cpp wsg50_sim.cpp wsg50_link.cpp wsg50_driver.cpp)
target_include_directories(mcakit_gripper PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mcakit_gripper PUBLIC mcakit::framework)
