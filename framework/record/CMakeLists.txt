# mcakit::record: MCAP writer and reader, the Recorder (mca/recorder.h). Its own library, so
# that a plugin linking only mcakit::framework pulls in neither zstd nor lz4.
find_library(MCA_ZSTD_LIB zstd REQUIRED)
find_library(MCA_LZ4_LIB lz4 REQUIRED)
find_path(MCA_ZSTD_INCLUDE zstd.h REQUIRED)
find_path(MCA_LZ4_INCLUDE lz4frame.h REQUIRED)
mca_framework_library(record SOURCES src/mcap_writer.cpp src/mcap_reader.cpp src/mcap_recover.cpp src/recorder.cpp src/record_section.cpp
  src/mcap_parse.cpp)
target_include_directories(mcakit_record PRIVATE ${MCA_ZSTD_INCLUDE} ${MCA_LZ4_INCLUDE})
target_link_libraries(mcakit_record PUBLIC mcakit_framework mcakit_channels PRIVATE ${MCA_ZSTD_LIB} ${MCA_LZ4_LIB})
