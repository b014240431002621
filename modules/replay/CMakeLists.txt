# replay.Mcap: recordings played back as mock sensors (reads MCAP with mcakit::record).
mca_module_library(replay mcap_replay.cpp)
target_link_libraries(mcakit_replay PUBLIC mcakit::framework mcakit::record mcakit_vision opencv_core opencv_imgcodecs opencv_imgproc)
