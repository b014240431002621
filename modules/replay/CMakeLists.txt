# replay.Mcap: recordings played back as mock sensors (reads MCAP with mcakit::record).
add_library(mcakit_replay OBJECT mcap_replay.cpp)
target_include_directories(mcakit_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mcakit_replay PUBLIC mcakit::framework mcakit::record mcakit_vision opencv_core opencv_imgcodecs opencv_imgproc)
