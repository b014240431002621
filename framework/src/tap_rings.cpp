// The lock-free rings between the loops and one consumer thread (mca/tap_rings.h).
#include "mca/tap_rings.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

#include "mca/part.h"

namespace mca {

// ---- wake-up ---------------------------------------------------------------------------

TapWake::TapWake() : fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (fd_ < 0) throw std::runtime_error(std::string("cannot make an eventfd for the taps' wake-up: ") + std::strerror(errno));
}
TapWake::~TapWake() { close(fd_); }

void TapWake::sleep() noexcept {
  sleeping_.store(true, std::memory_order_relaxed);
  // pairs with the fence in notify(): either the consumer's look at the rings sees the
  // push, or the producer sees the flag up
  std::atomic_thread_fence(std::memory_order_seq_cst);
}

void TapWake::consume() noexcept {
  uint64_t v;
  while (read(fd_, &v, sizeof v) < 0 && errno == EINTR) {
  }
}

void TapWake::notify() noexcept {
  std::atomic_thread_fence(std::memory_order_seq_cst);
  if (!sleeping_.load(std::memory_order_relaxed) || !sleeping_.exchange(false, std::memory_order_acq_rel)) return;
  const uint64_t one = 1;
  ssize_t r;
  do r = write(fd_, &one, sizeof one);  // EAGAIN: the counter is full, the consumer is awake anyway
  while (r < 0 && errno == EINTR);
  writes_.fetch_add(1, std::memory_order_relaxed);
}

// ---- taps ------------------------------------------------------------------------------

// What both kinds of tap share: the ring's indices, the drop count and the consumer's
// interest (the wake-up).
struct TapRings::RingTap : Tap {
  size_t capacity = 0;
  TapWake* wake = nullptr;
  alignas(64) std::atomic<size_t> head{0};
  alignas(64) std::atomic<size_t> tail{0};
  std::atomic<uint64_t> dropped{0};
  std::atomic<int64_t> from_ns{0};  // push only in cycles at or after (steady clock)

  bool wanted() const {
    const int64_t from = from_ns.load(std::memory_order_relaxed);
    if (from == 0) return true;
    if (from == kNever) return false;
    return std::chrono::steady_clock::now().time_since_epoch().count() >= from;  // vDSO: no syscall
  }
  // The slot to fill, or nullptr (full: counted).
  bool reserve(size_t& h) {
    h = head.load(std::memory_order_relaxed);
    if (h - tail.load(std::memory_order_acquire) >= capacity) {
      dropped.fetch_add(1, std::memory_order_relaxed);
      if (wake) wake->notify();
      return false;
    }
    return true;
  }
  void publish(size_t h) {
    head.store(h + 1, std::memory_order_release);
    if (wake) wake->notify();
  }
};

// One ring per loop: every cycle the values of all tapped vectors of that loop.
struct TapRings::LoopTap : RingTap {
  struct Span {
    const DataVector* src;  // its data() is read at capture time (values move into the arena at build)
    size_t n, offset, channel;
  };
  std::vector<Span> spans;
  size_t stride = 0;
  std::vector<double> values;
  std::vector<TimePoint> times;

  void capture(const CycleContext& ctx) override {
    size_t h;
    if (!wanted() || !reserve(h)) return;
    size_t slot = h % capacity;
    double* out = values.data() + slot * stride;
    for (const Span& s : spans) std::memcpy(out + s.offset, s.src->data(), s.n * sizeof(double));
    times[slot] = ctx.now;
    publish(h);
  }
};

// One ring per blackboard, filled by its writer's loop after a cycle that published a version.
struct TapRings::BoardTap : RingTap {
  const BlackboardBase* board = nullptr;
  const BoardCodec* codec = nullptr;
  size_t channel = 0, slot_bytes = 0;
  std::vector<unsigned char> bytes;
  std::vector<size_t> sizes;
  std::vector<TimePoint> times;
  uint64_t last_seq = 0;  // loop thread only

  void capture(const CycleContext& ctx) override {
    uint64_t seq = board->sequence();
    if (seq == last_seq || !wanted()) return;  // not wanted yet: the newest version goes when it is
    last_seq = seq;
    size_t h;
    if (!reserve(h)) return;
    size_t slot = h % capacity;
    size_t n = codec->snapshot(*board, bytes.data() + slot * slot_bytes, slot_bytes);
    if (n == 0) {
      dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    sizes[slot] = n;
    times[slot] = ctx.now;
    publish(h);
  }
};

TapRings::RingTap* TapRings::tap(size_t i) const {
  if (i < loop_taps_.size()) return loop_taps_[i];
  return board_taps_.at(i - loop_taps_.size());
}

void TapRings::set_wake(TapWake* wake) {
  for (size_t i = 0; i < tap_count(); ++i) tap(i)->wake = wake;
}

void TapRings::set_interest(size_t i, int64_t from_ns) { tap(i)->from_ns.store(from_ns, std::memory_order_relaxed); }

bool TapRings::pending(size_t i) const {
  const RingTap* t = tap(i);
  return t->tail.load(std::memory_order_relaxed) != t->head.load(std::memory_order_acquire);
}

TapRings::TapRings(Part& part, std::vector<Channel> channels, size_t budget)
    : channels_(std::move(channels)), sequence_(channels_.size(), 0) {
  std::map<std::string, std::vector<size_t>> by_loop;
  std::vector<size_t> boards;
  for (size_t i = 0; i < channels_.size(); ++i) {
    const Channel& c = channels_[i];
    if (c.loop.empty()) continue;
    if (c.kind == ChannelKind::kVector) by_loop[c.loop].push_back(i);
    else boards.push_back(i);
  }
  const size_t vector_budget = boards.empty() ? budget : budget / 4;
  const size_t board_budget = budget - vector_budget;
  size_t doubles_per_cycle_all = 0;
  for (const auto& kv : by_loop)
    for (size_t i : kv.second) doubles_per_cycle_all += channels_[i].elements.size();
  for (const auto& kv : by_loop) {
    auto tap = std::make_unique<LoopTap>();
    for (size_t i : kv.second) {
      const DataVector& v = channels_[i].module->vec(channels_[i].vector);
      tap->spans.push_back({&v, v.size(), tap->stride, i});
      tap->stride += v.size();
    }
    // this loop's share of the budget, in proportion to its values per cycle
    const double share = double(vector_budget) * double(tap->stride) / double(std::max<size_t>(1, doubles_per_cycle_all));
    tap->capacity = std::clamp<size_t>(size_t(share / double(tap->stride * sizeof(double) + sizeof(TimePoint))), 16, 1 << 20);
    tap->values.assign(tap->capacity * tap->stride, 0.0);
    tap->times.assign(tap->capacity, TimePoint(0));
    ring_bytes_ += tap->values.size() * sizeof(double) + tap->times.size() * sizeof(TimePoint);
    tap_channels_.push_back(kv.second);
    loop_taps_.push_back(tap.get());
    part.add_tap(kv.first, std::move(tap));
  }
  for (size_t i : boards) {
    const Channel& c = channels_[i];
    auto tap = std::make_unique<BoardTap>();
    tap->board = c.board;
    tap->codec = c.codec.get();
    tap->channel = i;
    tap->slot_bytes = std::max<size_t>(1, c.codec->snapshot_size(*c.board));
    tap->capacity = std::clamp<size_t>(board_budget / boards.size() / tap->slot_bytes, 2, 256);
    tap->bytes.assign(tap->capacity * tap->slot_bytes, 0);
    tap->sizes.assign(tap->capacity, 0);
    tap->times.assign(tap->capacity, TimePoint(0));
    ring_bytes_ += tap->bytes.size();
    tap_channels_.push_back({i});
    board_taps_.push_back(tap.get());
    part.add_tap(c.loop, std::move(tap));
  }
}

TapRings::~TapRings() = default;

size_t TapRings::drain(const std::function<void(const RawTapMessage&)>& fn,
                       const std::function<bool(size_t, TimePoint)>& want) {
  size_t n = 0;
  for (LoopTap* t : loop_taps_) {
    for (;;) {
      size_t tail = t->tail.load(std::memory_order_relaxed);
      if (tail == t->head.load(std::memory_order_acquire)) break;
      size_t slot = tail % t->capacity;
      const double* vals = t->values.data() + slot * t->stride;
      for (const auto& s : t->spans) {
        const uint64_t seq = sequence_[s.channel]++;
        if (want && !want(s.channel, t->times[slot])) continue;
        RawTapMessage m;
        m.channel = s.channel;
        m.time = t->times[slot];
        m.sequence = seq;
        m.values = vals + s.offset;
        fn(m);
        ++n;
      }
      t->tail.store(tail + 1, std::memory_order_release);
    }
  }
  for (BoardTap* t : board_taps_) {
    for (;;) {
      size_t tail = t->tail.load(std::memory_order_relaxed);
      if (tail == t->head.load(std::memory_order_acquire)) break;
      size_t slot = tail % t->capacity;
      const uint64_t seq = sequence_[t->channel]++;
      if (!want || want(t->channel, t->times[slot])) {
        RawTapMessage m;
        m.channel = t->channel;
        m.time = t->times[slot];
        m.sequence = seq;
        m.bytes = t->bytes.data() + slot * t->slot_bytes;
        m.size = t->sizes[slot];
        fn(m);
        ++n;
      }
      t->tail.store(tail + 1, std::memory_order_release);
    }
  }
  return n;
}

uint64_t TapRings::dropped(size_t i) const {
  uint64_t d = 0;
  for (const LoopTap* t : loop_taps_)
    for (const auto& s : t->spans)
      if (s.channel == i) d += t->dropped.load(std::memory_order_relaxed);
  for (const BoardTap* t : board_taps_)
    if (t->channel == i) d += t->dropped.load(std::memory_order_relaxed);
  return d;
}


}  // namespace mca
