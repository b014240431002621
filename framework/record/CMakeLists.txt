# mcakit::record: MCAP writer and reader, the Recorder (mca/recorder.h). Its own library, so
# that a plugin linking only mcakit::framework pulls in neither zstd nor lz4.
find_library(MCA_ZSTD_LIB zstd REQUIRED)
find_library(MCA_LZ4_LIB lz4 REQUIRED)
find_path(MCA_ZSTD_INCLUDE zstd.h REQUIRED)
find_path(MCA_LZ4_INCLUDE lz4frame.h REQUIRED)
add_library(mcakit_record SHARED src/mcap_writer.cpp src/mcap_reader.cpp src/mcap_recover.cpp src/recorder.cpp src/record_section.cpp
  src/mcap_parse.cpp src/json_limits.cpp)
add_library(mcakit::record ALIAS mcakit_record)
set_target_properties(mcakit_record PROPERTIES OUTPUT_NAME mcakit_record EXPORT_NAME record
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(mcakit_record PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(mcakit_record PRIVATE ${MCA_ZSTD_INCLUDE} ${MCA_LZ4_INCLUDE})
target_link_libraries(mcakit_record PUBLIC mcakit_framework mcakit_channels PRIVATE ${MCA_ZSTD_LIB} ${MCA_LZ4_LIB})
install(TARGETS mcakit_record EXPORT mcakitTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/mca DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
