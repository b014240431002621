// Channels: the one description of what a part exposes to the outside, shared by the
// recorder, the live server and remote edges, so that a channel looks the same everywhere. A
// topic per non-empty data vector of every module and group ("/hand/controller/so"), and a
// topic per blackboard whose type has a codec ("/blackboards/left_image"), each followed by
// its type's views. This is the description only; the encodings (message formats and their
// schemas) are the channels library's (mca/channels.h), the taps are mca/tap_rings.h.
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
#include "mca/time.h"

namespace mca {

class Part;
class Module;

// How a blackboard type becomes messages (registered with its BlackboardType, e.g. the
// vision library's `image`). Every function but snapshot() runs off the loop.
struct BoardCodec {
  // A view (BlackboardType::views): its channel's topic is /blackboards/<board>/<suffix>.
  std::string topic_suffix;
  std::string schema_name;      // the schema's name in the message format it encodes to
  std::string schema_encoding;  // how the schema is written ("jsonschema")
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
  // How its messages are encoded: a board's from its codec; a vector's from the channels
  // library (mca/channels.h part_channels), empty in describe_channels().
  std::string message_encoding;  // "json"
  std::string schema_name;       // "mca.grasp.Controller.so"
  std::string schema_encoding;   // "jsonschema"
  std::string schema;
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
// followed by its type's views (/blackboards/<board>/<suffix>). Vector channels carry no
// encoding here (see Channel::message_encoding).
std::vector<Channel> describe_channels(const Part& part);
// "/g/m/so" for module path "g.m" and kind so.
std::string vector_topic(const std::string& module_path, VectorKind kind);
// Glob on topics: '*' any run of characters ('/' included), '?' one character, [..] a set.
bool topic_matches(const std::string& pattern, const std::string& topic);
// The channels whose topic matches any pattern (all when `patterns` is empty).
std::vector<Channel> select_channels(const std::vector<Channel>& all, const std::vector<std::string>& patterns);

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

}  // namespace mca
