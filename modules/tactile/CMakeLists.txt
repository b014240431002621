mca_module_library(tactile moments.cpp tactile_modules.cpp heatmap.cpp patch.cpp
                   dsacon_protocol.cpp dsacon_sim.cpp dsacon_driver.cpp)
# libutil: openpty() for the simulated sensor's pseudo terminal (dsacon_sim.cpp only)
target_link_libraries(mcakit_tactile PUBLIC mcakit::framework mcakit::channels opencv_imgproc opencv_imgcodecs PRIVATE util)
