// Channels: the one description of what a part exposes to the outside, shared by the
// recorder (MCAP files) and the live server (Foxglove WebSocket), so that a channel looks the
// same in both. A topic per non-empty data vector of every module and group
// ("/hand/controller/so"), JSON-encoded with a JSON schema whose properties are the element
// names (units in `description`), so that Foxglove plots "/hand/controller/so.grasp_error";
// and a topic per blackboard whose type has a codec ("/blackboards/left_image", images as
// foxglove.CompressedImage).
//
// Taps: ChannelTaps hands the values of chosen channels from the loops to one consumer thread
// through lock-free single-producer/single-consumer rings only (an Observer per loop for the
// vectors, a ring of raw snapshots per blackboard, filled by the writer's loop). A loop never
// waits, locks or allocates for the consumer: what the rings cannot take is dropped and
// counted per channel. Encoding (JSON, PNG) happens on the consumer's thread.
//
// Wake-up: a consumer that would rather sleep than poll (the live server) attaches a TapWake
// and tells each tap from when on its pushes are wanted (set_interest): a tap pushes only in
// cycles at or after that time (never, when nobody wants its channels) and then wakes the
// consumer if it sleeps: an atomic flag and at most one eventfd write per sleep, no
// allocation, lock or wait. Without a TapWake (the recorder) every cycle is pushed.
#pragma once
#include <atomic>
#include <cstdint>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "mca/blackboard.h"
#include "mca/data_vector.h"
#include "mca/observer.h"
#include "mca/record_config.h"
#include "mca/time.h"

namespace mca {

class Part;
class Module;

// How a blackboard type becomes messages (registered with its BlackboardType, e.g. the
// vision library's `image`). Every function but snapshot() runs off the loop.
struct BoardCodec {
  // A view (BlackboardType::views): its channel's topic is /blackboards/<board>/<suffix>.
  std::string topic_suffix;
  std::string schema_name;      // "foxglove.CompressedImage"
  std::string schema_encoding;  // "jsonschema"
  std::string schema;           // the schema text
  // Bytes one raw snapshot of `board` needs at most (configuration time).
  std::function<size_t(const BlackboardBase& board)> snapshot_size;
  // Real-time safe: copies the newest version into out[0, capacity) and returns the bytes
  // used, 0 when nothing is published or it does not fit. No allocation, lock or wait.
  std::function<size_t(const BlackboardBase& board, unsigned char* out, size_t capacity)> snapshot;
  // The message for a raw snapshot of `board` published at `stamp` (`stamp_ns`: its time
  // on the recording's time line). Throws std::runtime_error when it cannot encode.
  std::function<void(const unsigned char* raw, size_t n, const std::string& frame_id, uint64_t stamp_ns,
                     std::string& out)> encode;
  // Optional, for boards a remote subscription writes (images): the header every raw snapshot
  // of `board` has, from its configuration (nothing need be published), into out[0, capacity);
  // returns its bytes (the pixels follow it, snapshot_size() - header bytes of them).
  // Configuration time.
  std::function<size_t(const BlackboardBase& board, unsigned char* out, size_t capacity)> layout;
  // Optional, with `layout`: the inverse of snapshot(): writes a raw snapshot of n bytes into
  // the board's writer buffer (begin_write) and commits it stamped `stamp`. Only the board's
  // one writer calls it, on its loop: real-time safe, no allocation, lock or wait. False (and
  // nothing committed) when the snapshot does not fit the board's buffers.
  std::function<bool(BlackboardBase& board, const unsigned char* raw, size_t n, TimePoint stamp)> restore;
};

enum class ChannelKind { kVector, kBlackboard };

struct Channel {
  uint16_t id = 0;               // 1, 2, ... in the order of part_channels()
  std::string topic;             // "/hand/controller/so", "/blackboards/left_image"
  ChannelKind kind = ChannelKind::kVector;
  std::string message_encoding;  // "json"
  std::string schema_name;       // "mca.grasp.Controller.so", "foxglove.CompressedImage"
  std::string schema_encoding;   // "jsonschema"
  std::string schema;            // JSON schema text
  std::string loop;              // the loop whose cycles produce it ("" = none: not tappable)
  // kVector
  const Module* module = nullptr;
  VectorKind vector = VectorKind::kSO;
  std::vector<std::string> elements;  // element names, in vector order
  // kBlackboard
  BlackboardBase* board = nullptr;
  std::shared_ptr<const BoardCodec> codec;
};

// Every channel of a built part: vectors of every module and group below the root, depth
// first in declaration order, SI SO CI CO; then blackboards with a codec, by name, each
// followed by its type's views (/blackboards/<board>/<suffix>).
std::vector<Channel> part_channels(const Part& part);
// "/g/m/so" for module path "g.m" and kind so.
std::string vector_topic(const std::string& module_path, VectorKind kind);
// Glob on topics: '*' any run of characters ('/' included), '?' one character, [..] a set.
bool topic_matches(const std::string& pattern, const std::string& topic);
// The channels whose topic matches any pattern (all when `patterns` is empty).
std::vector<Channel> select_channels(const std::vector<Channel>& all, const std::vector<std::string>& patterns);
// Throws ConfigError at the pattern's location (RecordConfig::where_of "select.N") when a
// pattern of `select` matches no channel of `all`, listing the topics.
void check_record_select(const std::vector<Channel>& all, const RecordConfig& config);

// JSON text helpers, shared by the encoders (no JSON library in the core).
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
// Foxglove's published JSON schema of "foxglove.RawImage", "foxglove.SceneUpdate" or
// "foxglove.FrameTransform" (std::invalid_argument for another name).
const std::string& foxglove_schema(const std::string& name);

// The wake-up of one consumer thread by the taps of every loop (Linux eventfd).
class TapWake {
 public:
  TapWake();  // throws std::runtime_error when no eventfd can be made
  ~TapWake();
  TapWake(const TapWake&) = delete;
  TapWake& operator=(const TapWake&) = delete;
  int fd() const { return fd_; }  // readable after a notify(); wait on it with poll/epoll/asio
  // Consumer: about to wait. Call sleep(), then look at the rings (ChannelTaps::pending) and
  // wait on fd() only when nothing is due there: a push that raced with the look has then
  // seen the flag and written the eventfd.
  void sleep() noexcept;
  void awake() noexcept { sleeping_.store(false, std::memory_order_relaxed); }
  void consume() noexcept;  // reads (clears) the eventfd counter; never blocks
  // Producer (a loop, real time): wakes the consumer if it sleeps; the first push after a
  // sleep() writes the eventfd, the others find the flag down. No allocation, lock or wait.
  void notify() noexcept;
  uint64_t notifications() const { return writes_.load(std::memory_order_relaxed); }  // eventfd writes

 private:
  int fd_ = -1;
  alignas(64) std::atomic<bool> sleeping_{false};
  std::atomic<uint64_t> writes_{0};
};

// BoardCodec::snapshot of a board of a trivially copyable type T: a memcpy of the newest
// version (0 when none is published or it does not fit). Real-time safe.
template <class T>
size_t plain_board_snapshot(const BlackboardBase& b, unsigned char* out, size_t capacity) {
  static_assert(std::is_trivially_copyable_v<T>, "a raw snapshot is a memcpy");
  if (capacity < sizeof(T)) return 0;
  auto r = static_cast<const Blackboard<T>&>(b).read();
  if (!r) return 0;
  std::memcpy(out, static_cast<const void*>(&*r), sizeof(T));
  return sizeof(T);
}

// A message a tap delivers: its channel (index into ChannelTaps::channels()), the cycle time
// that produced it (ns on the part's clock) and its encoded bytes.
struct TapMessage {
  size_t channel = 0;
  TimePoint time{0};
  uint64_t sequence = 0;  // per channel, 0, 1, ...
  const std::string* data = nullptr;
};

class ChannelTaps {
 public:
  // Attaches taps for `channels` to `part` (built, not yet started; under the simulated clock
  // also between run_for calls). `budget_bytes` bounds the memory of all rings together.
  // Channels without a loop (a board nobody writes) are kept but never deliver.
  ChannelTaps(Part& part, std::vector<Channel> channels, size_t budget_bytes);
  ~ChannelTaps();
  ChannelTaps(const ChannelTaps&) = delete;
  ChannelTaps& operator=(const ChannelTaps&) = delete;

  const std::vector<Channel>& channels() const { return channels_; }
  // Consumer thread: encodes and hands over every waiting message, oldest first per ring;
  // returns how many. An encoder error is counted as a drop of that channel, once said in
  // `error` (when given).
  size_t drain(const std::function<void(const TapMessage&)>& fn, std::string* error = nullptr);
  // The same, but a message is encoded and handed over only when `want(channel, time)` says
  // so (a live server: subscribed and due); the others are taken from the rings unencoded.
  size_t drain(const std::function<void(const TapMessage&)>& fn, std::string* error,
               const std::function<bool(size_t channel, TimePoint time)>& want);
  // The wake-up (before part.start(); nullptr detaches): see TapWake.
  void set_wake(TapWake* wake);
  // Consumer (before the first drain): added to the stamp a board message carries inside
  // (its codec's `timestamp`), so that it is on the consumer's log time line: the wall clock
  // on the real clock (as Foxglove and ROS expect header stamps), the virtual time under the
  // simulated one (offset 0). The TapMessage's own time stays the cycle's monotonic time.
  void set_stamp_offset(int64_t ns) { stamp_offset_ns_ = ns; }
  // The taps (one per loop with vector channels, one per blackboard channel) and the
  // channels (indices into channels()) each one carries.
  size_t tap_count() const { return tap_channels_.size(); }
  const std::vector<size_t>& tap_channels(size_t tap) const { return tap_channels_[tap]; }
  // Consumer: tap `tap` pushes only in cycles from `from_ns` on (steady_clock ns since its
  // epoch; 0, the default, every cycle; kNever: not at all, and no drop is counted).
  static constexpr int64_t kNever = INT64_MAX;
  void set_interest(size_t tap, int64_t from_ns);
  // Consumer: whether a message waits in tap `tap`'s ring.
  bool pending(size_t tap) const;
  // Messages of channel i that the rings could not take, or that failed to encode (any thread).
  uint64_t dropped(size_t i) const;
  uint64_t total_dropped() const;
  size_t ring_bytes() const { return ring_bytes_; }  // memory the rings hold

 private:
  struct RingTap;
  struct LoopTap;
  struct BoardTap;
  RingTap* tap(size_t i) const;
  std::vector<Channel> channels_;
  std::vector<LoopTap*> loop_taps_;    // owned by the part
  std::vector<BoardTap*> board_taps_;  // owned by the part
  std::vector<std::vector<size_t>> tap_channels_;  // loop taps first, then board taps
  std::vector<uint64_t> sequence_;
  std::vector<std::atomic<uint64_t>> encode_failures_;
  std::string scratch_;
  int64_t stamp_offset_ns_ = 0;
  size_t ring_bytes_ = 0;
};

}  // namespace mca
