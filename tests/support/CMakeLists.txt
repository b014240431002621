# Allocation counting for the tests that keep the real-time paths allocation-free.
add_library(mca_alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(mca_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# GCC 12 warns on free() in a replaced operator delete although malloc allocated it.
target_compile_options(mca_alloc_counter PRIVATE -Wno-mismatched-new-delete)
