# mcakit::live: the Foxglove WebSocket server of a part (mca/live_server.h) and its client
# (mca/live_client.h, used by `mca live` and the tests). Its own library, so that a plugin
# linking only mcakit::framework pulls in neither Boost.Beast nor nlohmann-json.
find_package(nlohmann_json 3 REQUIRED)
add_library(mcakit_live SHARED
  src/live_server.cpp src/session.cpp src/fan_out.cpp src/stats_channel.cpp
  src/protocol.cpp src/client_protocol.cpp src/parameters.cpp src/client_publish.cpp
  src/live_client.cpp src/live_section.cpp)
add_library(mcakit::live ALIAS mcakit_live)
set_target_properties(mcakit_live PROPERTIES OUTPUT_NAME mcakit_live EXPORT_NAME live
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(mcakit_live PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Its public headers name only the standard library and mcakit::framework: nlohmann-json and
# Boost (Beast, Asio) stay private, so an installed consumer needs neither.
target_link_libraries(mcakit_live PUBLIC mcakit_framework mcakit_channels PRIVATE nlohmann_json::nlohmann_json Boost::headers Threads::Threads)
install(TARGETS mcakit_live EXPORT mcakitTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/mca DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
