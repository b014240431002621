// Remote edges: what a part publishes to and subscribes from other parts (`remote:` in a
// config, read by this library's `remote:` section), and the real-time ends of those edges;
// the middleware side (Cyclone DDS, topics as ROS 2 sees them) is mca/dds_bridge.h.
//
//  - A subscription is a module (RemoteInput, named like the subscription, added to the group
//    of its target) whose SO holds the newest accepted sample followed by status elements
//    `<name>_age_s` (seconds since the sample arrived; -1 before the first), `<name>_alive`
//    (1 while a sample younger than max_age is there and the publisher is alive),
//    `<name>_received`, `<name>_rejected` (wrong size, NaN/inf), `<name>_foreign`
//    (publishers of the topic name with another type) and `<name>_incompatible` (publishers
//    refused for incompatible QoS), `<name>_stale` (samples already older than max_age when
//    they arrived, by their source time: never used). `<name>_received` counts every sample
//    that arrived, as the summary does. An edge from its SO to the target (`to:`) is added when the part is
//    built, so the sample reaches the target in the cycle it is taken, like a cross-loop edge:
//    the middleware's thread writes into a lock-free latest-value mailbox, the module takes the
//    newest sample at the start of its sense phase.
//  - A subscription of images (`to_blackboard:`, sensor_msgs/msg/Image) is a module
//    (RemoteBoardInput, type remote.ImageSubscription, in the subscription's `group`; with one
//    top-level group, that one) that is the board's one writer. Its SO holds the same status
//    elements. The middleware's thread checks each image against the board's configured size
//    and format (width, height, encoding, step, data length; rejected ones are counted in
//    `<name>_rejected` and never copied) and copies an accepted one's pixels into a latest-value
//    mailbox preallocated for the board; at the start of its sense phase the module copies the
//    newest into the board (begin_write, commit), stamped with its arrival time as the vector
//    subscription's age is (under the simulated clock, the cycle that takes it).
//  - A publication is a tap (RemoteOutlet) on the source's loop: after the cycle it copies the
//    selected values into a latest-value mailbox and wakes the publishing thread (a futex wake,
//    no lock, no allocation; no system call at all while that thread polls); that thread
//    writes the sample. It learns each publication's cadence and polls briefly around the
//    moment the next sample is due (WakeWord::wait_spinning), so that the hand-over does not
//    cost a thread wake-up.
#pragma once
#include <atomic>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <typeindex>
#include <vector>

#include "mca/blackboard.h"
#include "mca/edge.h"
#include "mca/error.h"
#include "mca/module.h"
#include "mca/observer.h"
#include "mca/remote_config.h"
#include "mca/time.h"

namespace mca {

class Part;
class Registry;
struct BoardCodec;

// What the middleware's threads tell a subscription module besides its samples (counters of
// received and refused samples, the publisher's liveliness); the loop reads them.
struct RemoteInputStatus {
  std::atomic<bool> writer_alive{true};  // false while the publisher is lost (liveliness, deadline)
  std::atomic<uint64_t> received{0}, deadline_missed{0}, foreign_type{0};
  std::atomic<uint64_t> lost_writers{0};
  std::atomic<uint64_t> incompatible{0};  // requested-incompatible-QoS events (a writer refused)
  std::atomic<uint64_t> stale{0};         // samples older than max_age on arrival: never used
  // Optional (benchmarks, tools): a futex word the middleware wakes after each published sample.
  std::atomic<int>* notify = nullptr;
};

// The receiving end of a subscription (see above). The middleware side writes the mailbox
// and the counters from its own thread; the loop reads them.
class RemoteInput : public Module, public RemoteInputStatus {
 public:
  // Set by the loader before build().
  std::string target;   // endpoint relative to the parent group ("controller.si[a, b]"), or ""
  size_t fixed_size = 0;  // without a target
  Duration max_age{0};
  std::string topic;
  SourceLocation where;

  void configure() override;
  void start() override;
  void sense() override;
  void health(std::ostream& out) const override;

  size_t size() const { return n_; }  // values per sample
  const std::vector<std::string>& element_names() const { return names_; }
  // Middleware thread: the newest accepted sample goes into mailbox().write_buffer()
  // [0, size()), the time it was sent (monotonic ns; its arrival less its age on arrival,
  // which ages it) into [size()], its arrival (monotonic ns) into [size() + 1], then
  // mailbox().publish().
  Mailbox& mailbox() { return *mailbox_; }
  std::atomic<uint64_t> rejected_size{0}, rejected_nan{0};

 private:
  size_t n_ = 0;
  std::vector<std::string> names_;
  std::unique_ptr<Mailbox> mailbox_;
  TimePoint arrival_{0};
  bool have_ = false;
  uint64_t taken_ = 0;
};

// A writer port of a board whose C++ type the core does not know (a cv::Mat image board):
// bound and checked like a BlackboardWriter<T> (one writer per board), written through the
// board type's codec (BoardCodec::restore).
class BoardWriterPort : public BlackboardPortBase {
 public:
  BoardWriterPort(Module* owner, std::string port, std::type_index type, std::string description)
      : BlackboardPortBase(owner, std::move(port), type, true, true, std::move(description)) {}
};

// The receiving end of an image subscription (see above): the writer of blackboard `board`.
class RemoteBoardInput : public Module, public RemoteInputStatus {
 public:
  // `board_type`: the C++ type of the target board (its writer port's type); `registry`: the
  // part's (Part::registry()), where the board's codec is found.
  RemoteBoardInput(std::type_index board_type, const Registry& registry);
  // Set by the loader before build().
  std::string board;  // the target blackboard's name
  Duration max_age{0};
  std::string topic;
  SourceLocation where;        // the subscription entry
  SourceLocation board_where;  // its to_blackboard

  void configure() override;
  void start() override;
  void sense() override;
  void health(std::ostream& out) const override;

  // Configured: the raw snapshot header of the board (mca/channel.h: int32 rows, cols, OpenCV
  // type, 1 for RGB order else 0) that every accepted image matches, and its pixel bytes.
  int rows() const { return layout_[0]; }
  int cols() const { return layout_[1]; }
  int cv_type() const { return layout_[2]; }
  bool rgb() const { return layout_[3] == 1; }
  size_t pixel_bytes() const { return pixel_bytes_; }
  // Middleware thread: an accepted image's pixels (pixel_bytes() of them, row by row without
  // padding) go to pixels(), its arrival time (monotonic ns) to set_arrival(), then publish().
  // Real-time safe: no allocation, lock or wait.
  unsigned char* pixels() { return reinterpret_cast<unsigned char*>(mailbox_->write_buffer() + 1) + kHeader; }
  void set_arrival(int64_t ns) { mailbox_->write_buffer()[0] = double(ns); }
  void publish() {
    std::memcpy(reinterpret_cast<unsigned char*>(mailbox_->write_buffer() + 1), layout_, kHeader);
    mailbox_->publish();
  }
  BoardWriterPort& port() { return port_; }
  std::atomic<uint64_t> rejected{0};  // images that do not fit the board
  std::atomic<uint64_t> restore_failed{0};  // accepted, but the board refused them (none expected)

 private:
  static constexpr size_t kHeader = 16;
  BoardWriterPort port_;
  const Registry& registry_;
  const BoardCodec* codec_ = nullptr;
  int32_t layout_[4] = {0, 0, 0, 0};
  size_t pixel_bytes_ = 0;
  std::unique_ptr<Mailbox> mailbox_;  // [0] arrival ns, then the raw snapshot (header, pixels)
  TimePoint arrival_{0};
  bool have_ = false;
  uint64_t taken_ = 0;
};

// How a loop's taps wake the publishing thread: a sequence word (a futex) and a flag the
// thread sets while it sleeps, so that a loop makes the wake-up system call only when the
// thread sleeps (not once per cycle while it is busy writing).
struct WakeWord {
  std::atomic<int> seq{0};
  std::atomic<int> sleeping{0};
  void wake();                           // real-time safe: no lock, a syscall only when needed
  int snapshot() const { return seq.load(std::memory_order_seq_cst); }
  void wait(int seen, Duration timeout);  // the publishing thread: until seq != seen or timeout
  // The publishing thread, cycle-synchronous: sleeps (as wait()) until `spin_from` or a wake,
  // then polls `seq` without sleeping until `spin_from + spin_for`, so that it is already
  // running when a sample expected in that window arrives (and the loop makes no system call);
  // nothing came: waits as wait() does. Returns true when the sample came while it polled.
  // Polling yields the CPU between looks (sched_yield), so a loop thread that wakes on the
  // same CPU runs at once instead of after the window. When the sleep before the window ended
  // by its timeout, `*late_ns` (if given) gets how long after `spin_from` it ended.
  bool wait_spinning(int seen, TimePoint spin_from, Duration spin_for, Duration timeout, int64_t* late_ns = nullptr);
};

// The sending end of a vector publication: a tap on the source's loop.
class RemoteOutlet : public Tap {
 public:
  RemoteOutlet(const DataVector* src, std::vector<uint32_t> idx, uint64_t every_n, WakeWord* wake);
  void capture(const CycleContext& ctx) override;  // real-time safe
  // Publishing thread: the newest values (size() of them, then the capture time in ns on the
  // monotonic clock) if new since the last call, else nullptr.
  const double* take() { return mailbox_.take(); }
  size_t size() const { return idx_.size(); }
  uint64_t captured() const { return mailbox_.published(); }
  // The monotonic time (ns, the real clock also under the simulated one) of the newest capture.
  int64_t captured_at() const { return captured_at_.load(std::memory_order_acquire); }

 private:
  std::atomic<int64_t> captured_at_{0};
  const DataVector* src_;
  std::vector<uint32_t> idx_;
  uint64_t every_n_;
  uint64_t count_ = 0;
  WakeWord* wake_;
  Mailbox mailbox_;
};

// The sending end of a blackboard publication (images): a tap on the board writer's loop that,
// every `every_n`-th cycle, copies the board's newest version with its codec's raw snapshot
// (mca/channel.h BoardCodec::snapshot; the image codec's is a 16-byte header of rows, cols,
// OpenCV type, RGB flag, then the pixels) into a latest-value buffer and wakes the publisher.
class RemoteBoardOutlet : public Tap {
 public:
  RemoteBoardOutlet(const BlackboardBase* board, std::shared_ptr<const BoardCodec> codec, uint64_t every_n,
                    WakeWord* wake);
  void capture(const CycleContext& ctx) override;  // real-time safe
  // Publishing thread: the newest snapshot (bytes, their number in `n`, the capture time in
  // `stamp_ns`), or nullptr when nothing new.
  const unsigned char* take(size_t& n, int64_t& stamp_ns);
  uint64_t captured() const { return mailbox_.published(); }
  int64_t captured_at() const { return captured_at_.load(std::memory_order_acquire); }

 private:
  std::atomic<int64_t> captured_at_{0};
  const BlackboardBase* board_;
  std::shared_ptr<const BoardCodec> codec_;
  size_t capacity_;
  uint64_t every_n_;
  uint64_t count_ = 0;
  WakeWord* wake_;
  Mailbox mailbox_;  // [0] bytes used, [1] capture time, then the bytes
};

// What a vector publication reads, resolved in a built part.
struct RemoteSource {
  const Module* module = nullptr;
  VectorKind kind = VectorKind::kSO;
  std::vector<uint32_t> indices;
  std::vector<std::string> names;
  std::string loop;
  Duration loop_period{0};
};
// Throws ConfigError at the entry's `from` location.
RemoteSource resolve_remote_source(const Part& part, const RemotePublish& p);

// What a blackboard publication reads: the board, its codec, the loop of its writer.
struct RemoteBoardSource {
  const BlackboardBase* board = nullptr;
  std::shared_ptr<const BoardCodec> codec;
  std::string loop;
  Duration loop_period{0};
};
RemoteBoardSource resolve_remote_board(const Part& part, const RemotePublish& p);

// Checks a built part's `remote:` block: sources resolve, the type fits the source and the
// target (vectors: Float64MultiArray, JointState or an mcakit_msgs record of the record's size;
// blackboards: Image of an image board), rates are not above the source loop's rate, a topic
// published and subscribed in one part has one type and one size. Throws ConfigError with the
// entry's file:line.
void check_remote(const Part& part);

// Wakes a thread waiting on `word` (futex); real-time safe (one system call, no lock).
void futex_wake(std::atomic<int>* word);
// Waits until `word` differs from `seen` or `timeout` passed.
void futex_wait(std::atomic<int>* word, int seen, Duration timeout);

}  // namespace mca
