# mcakit::live: the Foxglove WebSocket server of a part (mca/live_server.h) and its client
# (mca/live_client.h, used by `mca live` and the tests). Its own library, so that a plugin
# linking only mcakit::framework pulls in neither Boost.Beast nor nlohmann-json.
find_package(nlohmann_json 3 REQUIRED)
mca_framework_library(live SOURCES
  src/live_server.cpp src/session.cpp src/fan_out.cpp src/stats_channel.cpp
  src/protocol.cpp src/client_protocol.cpp src/parameters.cpp src/client_publish.cpp
  src/live_client.cpp src/live_section.cpp)
# Its public headers name only the standard library and mcakit::framework: nlohmann-json and
# Boost (Beast, Asio) stay private, so an installed consumer needs neither.
target_link_libraries(mcakit_live PUBLIC mcakit_framework mcakit_channels PRIVATE nlohmann_json::nlohmann_json Boost::headers Threads::Threads)
