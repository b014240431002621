# mcakit::channels: the encodings of a part's channels (JSON, base64, Foxglove schemas) and
# the taps that encode on the consumer's thread (mca/channels.h), shared by mcakit::live,
# mcakit::record and the board codecs of the module libraries. No dependency but the core.
add_library(mcakit_channels SHARED src/json_text.cpp src/channel_encoding.cpp src/foxglove_schemas.cpp)
add_library(mcakit::channels ALIAS mcakit_channels)
set_target_properties(mcakit_channels PROPERTIES OUTPUT_NAME mcakit_channels EXPORT_NAME channels
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(mcakit_channels PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mcakit_channels PUBLIC mcakit_framework)
install(TARGETS mcakit_channels EXPORT mcakitTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/mca DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
