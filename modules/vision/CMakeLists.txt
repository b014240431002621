add_library(mcakit_vision OBJECT stereo_rig.cpp features.cpp grasp_planner.cpp stereo_matcher.cpp vision_modules.cpp image_source.cpp overlay.cpp image_board.cpp input_limits.cpp)
target_include_directories(mcakit_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mcakit_vision PUBLIC mcakit::framework Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_videoio)
