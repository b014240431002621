mca_module_library(gripper wsg50_protocol.cpp wsg50_sim.cpp wsg50_link.cpp wsg50_driver.cpp)
target_link_libraries(mcakit_gripper PUBLIC mcakit::framework)
