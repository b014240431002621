# The command line of part executables and `mca run` (mca/part_main.h): a small static
# library, so that the framework library itself needs no Boost.
add_library(mcakit_part_main STATIC part_main.cpp)
add_library(mcakit::part_main ALIAS mcakit_part_main)
target_include_directories(mcakit_part_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# mcakit::dds is linked in any build: without Cyclone DDS it is the stub that refuses `remote:`.
target_link_libraries(mcakit_part_main PUBLIC mcakit::framework PRIVATE mcakit::record mcakit::live mcakit::dds Boost::program_options)
if(MCAKIT_DDS)
  target_compile_definitions(mcakit_part_main PRIVATE MCA_HAVE_DDS=1)
endif()
