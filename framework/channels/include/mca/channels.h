// mcakit::channels: how a part's channels (mca/channel.h) become messages, shared by the
// recorder (MCAP files) and the live server (Foxglove WebSocket), so that a channel looks the
// same in both. A vector channel is JSON with a JSON schema whose properties are the element
// names (units in `description`), so that Foxglove plots "/hand/controller/so.grasp_error";
// blackboards encode through their type's codec (images as foxglove.CompressedImage, plans as
// foxglove.ImageAnnotations and SceneUpdate, ...). Board codecs of the module libraries build
// their messages with the JSON and base64 helpers and take their schemas from here.
//
// ChannelTaps: the tap rings (mca/tap_rings.h) with the messages encoded on the consumer's
// thread.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mca/channel.h"
#include "mca/status.h"
#include "mca/tap_rings.h"

namespace mca {

// Every channel of a built part (describe_channels) with its encoding: vector channels as
// JSON with their JSON schema ("mca.<type>.<vector>").
std::vector<Channel> part_channels(const Part& part);

// JSON text helpers, shared by the encoders (no JSON library needed).
void append_json_string(std::string& out, std::string_view s);
// Shortest text that reads back as the same double; NaN and infinities become null.
void append_json_number(std::string& out, double v);
// {"k1":v1,"k2":v2,...} of numbers (a Foxglove Vector3, Quaternion, Color, Point2).
void append_json_numbers(std::string& out, std::initializer_list<std::pair<const char*, double>> fields);
// {"elem": value, ...} of a vector channel.
void append_vector_json(const Channel& c, const double* values, std::string& out);
std::string base64_encode(const unsigned char* data, size_t n);
// False on characters outside the alphabet or a bad length.
bool base64_decode(std::string_view text, std::string& out);
// The foxglove.CompressedImage JSON schema (fields as Foxglove publishes them).
const std::string& compressed_image_schema();
// Foxglove's published JSON schema of "foxglove.CompressedImage", "foxglove.RawImage",
// "foxglove.ImageAnnotations", "foxglove.SceneUpdate" or "foxglove.FrameTransform"
// (std::invalid_argument for another name).
const std::string& foxglove_schema(const std::string& name);

// A message a tap delivers: its channel (index into ChannelTaps::channels()), the cycle time
// that produced it (ns on the part's clock) and its encoded bytes.
struct TapMessage {
  size_t channel = 0;
  TimePoint time{0};
  uint64_t sequence = 0;  // per channel, 0, 1, ...
  const std::string* data = nullptr;
};

// What one ChannelTaps::drain did: the messages it handed over, and the first encoder error
// ("<topic>: <why>"; that message, like every other that failed, counted as a drop of its
// channel), ok when every message encoded.
struct TapDrain {
  size_t messages = 0;
  Status status;
};

class ChannelTaps {
 public:
  // Attaches taps for `channels` (part_channels, or a selection of them) to `part` (built, not
  // yet started; under the simulated clock also between run_for calls). `budget_bytes` bounds
  // the memory of all rings together.
  ChannelTaps(Part& part, std::vector<Channel> channels, size_t budget_bytes);
  ~ChannelTaps();
  ChannelTaps(const ChannelTaps&) = delete;
  ChannelTaps& operator=(const ChannelTaps&) = delete;

  const std::vector<Channel>& channels() const { return rings_.channels(); }
  // Consumer thread: encodes and hands over every waiting message, oldest first per ring. A
  // message that fails to encode is counted as a drop of its channel (see TapDrain).
  TapDrain drain(const std::function<void(const TapMessage&)>& fn);
  // The same, but a message is encoded and handed over only when `want(channel, time)` says
  // so (a live server: subscribed and due); the others are taken from the rings unencoded.
  TapDrain drain(const std::function<void(const TapMessage&)>& fn,
                 const std::function<bool(size_t channel, TimePoint time)>& want);
  void set_wake(TapWake* wake) { rings_.set_wake(wake); }  // see TapWake
  // Consumer (before the first drain): added to the stamp a board message carries inside
  // (its codec's `timestamp`), so that it is on the consumer's log time line: the wall clock
  // on the real clock (as Foxglove and ROS expect header stamps), the virtual time under the
  // simulated one (offset 0). The TapMessage's own time stays the cycle's monotonic time.
  void set_stamp_offset(int64_t ns) { stamp_offset_ns_ = ns; }
  size_t tap_count() const { return rings_.tap_count(); }
  const std::vector<size_t>& tap_channels(size_t tap) const { return rings_.tap_channels(tap); }
  static constexpr int64_t kNever = TapRings::kNever;
  void set_interest(size_t tap, int64_t from_ns) { rings_.set_interest(tap, from_ns); }
  bool pending(size_t tap) const { return rings_.pending(tap); }
  // Messages of channel i that the rings could not take, or that failed to encode (any thread).
  uint64_t dropped(size_t i) const;
  uint64_t total_dropped() const;
  size_t ring_bytes() const { return rings_.ring_bytes(); }

 private:
  TapRings rings_;
  std::vector<std::atomic<uint64_t>> encode_failures_;
  std::string scratch_;
  int64_t stamp_offset_ns_ = 0;
};

}  // namespace mca
