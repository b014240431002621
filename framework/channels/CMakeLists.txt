# mcakit::channels: the encodings of a part's channels (JSON, base64, Foxglove schemas) and
# the taps that encode on the consumer's thread (mca/channels.h), shared by mcakit::live,
# mcakit::record and the board codecs of the module libraries. No dependency but the core.
mca_framework_library(channels SOURCES src/json_text.cpp src/channel_encoding.cpp src/foxglove_schemas.cpp)
target_link_libraries(mcakit_channels PUBLIC mcakit_framework)
