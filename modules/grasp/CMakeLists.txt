mca_module_library(grasp hausdorff.cpp similarity.cpp frames.cpp frame_board.cpp tactile_visual_matcher.cpp grasp_controller.cpp)
target_link_libraries(mcakit_grasp PUBLIC mcakit::framework mcakit::channels mcakit_vision mcakit_tactile mcakit_sim Eigen3::Eigen PRIVATE yaml-cpp)
set_source_files_properties(frames.cpp PROPERTIES COMPILE_OPTIONS "-Wno-dangling-pointer")
