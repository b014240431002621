// Tap rings: hand the values of chosen channels (mca/channel.h) from the loops to one consumer
// thread through lock-free single-producer/single-consumer rings only: one ring per loop for
// the vectors, one ring of raw snapshots per blackboard, filled by the writer's loop. A loop
// never waits, locks or allocates for the consumer: what a ring cannot take is dropped and
// counted. What the consumer gets is raw (doubles, snapshot bytes); encoding them is the
// channels library's (mca/channels.h ChannelTaps), on the consumer's thread.
//
// Wake-up: a consumer that would rather sleep than poll (the live server) attaches a TapWake
// and tells each tap from when on its pushes are wanted (set_interest): a tap pushes only in
// cycles at or after that time (never, when nobody wants its channels) and then wakes the
// consumer if it sleeps: an atomic flag and at most one eventfd write per sleep, no
// allocation, lock or wait. Without a TapWake (the recorder) every cycle is pushed.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "mca/channel.h"
#include "mca/time.h"

namespace mca {

class Part;

// The wake-up of one consumer thread by the taps of every loop (Linux eventfd).
class TapWake {
 public:
  TapWake();  // throws std::runtime_error when no eventfd can be made
  ~TapWake();
  TapWake(const TapWake&) = delete;
  TapWake& operator=(const TapWake&) = delete;
  int fd() const { return fd_; }  // readable after a notify(); wait on it with poll/epoll/asio
  // Consumer: about to wait. Call sleep(), then look at the rings (TapRings::pending) and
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

// One raw message a ring delivers: its channel (index into TapRings::channels()), the cycle
// time that produced it (ns on the part's clock), and the values of a vector channel
// (channels()[channel].elements.size() doubles) or the raw snapshot of a board channel.
struct RawTapMessage {
  size_t channel = 0;
  TimePoint time{0};
  uint64_t sequence = 0;  // per channel, 0, 1, ...
  const double* values = nullptr;
  const unsigned char* bytes = nullptr;
  size_t size = 0;
};

class TapRings {
 public:
  // Attaches taps for `channels` to `part` (built, not yet started; under the simulated clock
  // also between run_for calls). `budget_bytes` bounds the memory of all rings together.
  // Channels without a loop (a board nobody writes) are kept but never deliver.
  TapRings(Part& part, std::vector<Channel> channels, size_t budget_bytes);
  ~TapRings();
  TapRings(const TapRings&) = delete;
  TapRings& operator=(const TapRings&) = delete;

  const std::vector<Channel>& channels() const { return channels_; }
  // Consumer thread: hands over every waiting message, oldest first per ring, and returns
  // how many. When `want` is given, a message is handed over only when want(channel, time)
  // says so (a live server: subscribed and due); the others are taken from the rings unseen
  // (their sequence numbers still count).
  size_t drain(const std::function<void(const RawTapMessage&)>& fn,
               const std::function<bool(size_t channel, TimePoint time)>& want = nullptr);
  void set_wake(TapWake* wake);  // before part.start(); nullptr detaches (see TapWake)
  // The taps (one per loop with vector channels, one per blackboard channel) and the
  // channels (indices into channels()) each one carries.
  size_t tap_count() const { return tap_channels_.size(); }
  const std::vector<size_t>& tap_channels(size_t tap) const { return tap_channels_[tap]; }
  // Consumer: tap `tap` pushes only in cycles from `from_ns` on (steady_clock ns since its
  // epoch; 0, the default, every cycle; kNever: not at all, and no drop is counted).
  static constexpr int64_t kNever = INT64_MAX;
  void set_interest(size_t tap, int64_t from_ns);
  bool pending(size_t tap) const;     // consumer: whether a message waits in tap `tap`'s ring
  uint64_t dropped(size_t i) const;   // messages of channel i the rings could not take (any thread)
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
  size_t ring_bytes_ = 0;
};

}  // namespace mca
