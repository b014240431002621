add_library(mcakit_tactile OBJECT moments.cpp tactile_modules.cpp heatmap.cpp patch.cpp
            dsacon_protocol.cpp dsacon_sim.cpp dsacon_driver.cpp)
target_include_directories(mcakit_tactile PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mcakit_tactile PUBLIC mcakit::framework mcakit::channels opencv_imgproc opencv_imgcodecs util)
