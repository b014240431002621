# mcakit::channels: the encodings of a part's channels (JSON, base64, Foxglove schemas), the
# taps that encode on the consumer's thread (mca/channels.h) and the bound on the nesting
# of JSON read from outside (mca/json_limits.h); shared by mcakit::live, mcakit::record and the
# board codecs of the module libraries. No dependency but the core.
mca_framework_library(channels SOURCES src/json_text.cpp src/channel_encoding.cpp src/foxglove_schemas.cpp src/json_limits.cpp)
target_link_libraries(mcakit_channels PUBLIC mcakit_framework)
