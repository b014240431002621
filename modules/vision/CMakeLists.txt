mca_module_library(vision opencv_threads.cpp stereo_rig.cpp file_storage.cpp plan_record.cpp plan_vector.cpp matches_vector.cpp plan_annotations.cpp features.cpp grasp_planner.cpp stereo_matcher.cpp stereo_search.cpp affine_refiner.cpp vision_modules.cpp image_source.cpp overlay.cpp image_board.cpp input_limits.cpp camera.cpp camera_frame.cpp camera_capture.cpp stereo_pair.cpp)
target_link_libraries(mcakit_vision PUBLIC mcakit::framework mcakit::channels Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_videoio)
# yaml-cpp reads the YAML form of calibration files and image lists (file_storage.cpp)
target_link_libraries(mcakit_vision PRIVATE yaml-cpp mcakit_internal)
set_source_files_properties(file_storage.cpp PROPERTIES COMPILE_OPTIONS "-Wno-dangling-pointer")  # yaml-cpp 0.7 headers trip GCC 12
