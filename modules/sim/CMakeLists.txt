add_library(mcakit_sim STATIC axis_plant.cpp)
target_include_directories(mcakit_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(mcakit_sim PUBLIC mcakit::framework)
