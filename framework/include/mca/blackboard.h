// Blackboard<T>: a named slot for large data (images, tactile frames, candidate lists).
// One writer module, any number of readers, possibly in other loops. Readers get the
// newest complete version with its sequence number and timestamp, without copying it;
// the writer never waits for a reader. All buffers are preallocated at configuration.
//
// How: slots = readers + 2 buffers, each with an atomic reader count. The writer fills a
// slot that is neither the newest nor held by a reader (one always exists) and publishes
// it by storing its index; a reader pins the newest slot and re-checks that it is still
// the newest before using it. A spare scratch buffer absorbs writes if tools pin more
// slots than were declared, so the writer still never blocks (such writes are counted).
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <typeindex>
#include <vector>

#include "mca/error.h"
#include "mca/time.h"

namespace mca {

class Module;
TimePoint module_now(const Module* m);  // the cycle time of m's loop (defined with Module)

class BlackboardBase {
 public:
  BlackboardBase(std::string name, std::type_index type) : name_(std::move(name)), type_(type) {}
  virtual ~BlackboardBase() = default;
  BlackboardBase(const BlackboardBase&) = delete;
  BlackboardBase& operator=(const BlackboardBase&) = delete;

  const std::string& name() const { return name_; }
  std::type_index type() const { return type_; }                // the C++ type of the data
  const std::string& type_name() const { return type_name_; }   // its registered name ("image")
  void set_type_name(std::string n) { type_name_ = std::move(n); }

  // Preallocates `readers + 2` slots plus the scratch buffer. Configuration time only.
  virtual void allocate(size_t readers) = 0;
  virtual size_t slot_count() const = 0;
  // Sequence number of the newest published version (0 before the first); any thread.
  uint64_t sequence() const { return last_seq_.load(std::memory_order_acquire); }
  // Writes that went to the scratch buffer because readers held every slot; any thread.
  uint64_t dropped_writes() const { return dropped_.load(std::memory_order_relaxed); }

  SourceLocation where;              // where the config declared it
  std::string writer;                // module path of the writer, once bound
  std::vector<std::string> readers;  // module paths of the readers, once bound

 protected:
  std::atomic<uint64_t> last_seq_{0};
  std::atomic<uint64_t> dropped_{0};

 private:
  std::string name_;
  std::type_index type_;
  std::string type_name_;
};

template <class T>
class Blackboard;

// A pinned, read-only view of one published version. Move-only; unpins on destruction.
template <class T>
class BlackboardRead {
 public:
  BlackboardRead() = default;
  BlackboardRead(BlackboardRead&& o) noexcept : bb_(o.bb_), slot_(o.slot_) { o.bb_ = nullptr; }
  BlackboardRead& operator=(BlackboardRead&& o) noexcept {
    if (this != &o) {
      release();
      bb_ = o.bb_;
      slot_ = o.slot_;
      o.bb_ = nullptr;
    }
    return *this;
  }
  ~BlackboardRead() { release(); }

  bool valid() const { return bb_ != nullptr; }  // false before the first commit
  explicit operator bool() const { return valid(); }
  const T& operator*() const { return bb_->data_[slot_]; }
  const T* operator->() const { return &bb_->data_[slot_]; }
  const T& get() const { return bb_->data_[slot_]; }
  uint64_t sequence() const { return bb_->hdr_[slot_].seq; }       // 1, 2, ... per commit
  TimePoint timestamp() const { return bb_->hdr_[slot_].stamp; }   // the writer's cycle time
  void release() {  // unpins early (the destructor does it otherwise)
    if (bb_) bb_->hdr_[slot_].refs.fetch_sub(1, std::memory_order_seq_cst);
    bb_ = nullptr;
  }

 private:
  friend class Blackboard<T>;
  BlackboardRead(const Blackboard<T>* bb, int slot) : bb_(bb), slot_(slot) {}
  const Blackboard<T>* bb_ = nullptr;
  int slot_ = 0;
};

template <class T>
class Blackboard : public BlackboardBase {
 public:
  // `prototype` initialises every slot at allocation (e.g. a 640x480 image).
  explicit Blackboard(std::string name, std::function<void(T&)> prototype = {})
      : BlackboardBase(std::move(name), std::type_index(typeid(T))), prototype_(std::move(prototype)) {}

  void allocate(size_t readers) override {
    size_t n = readers + 2;
    data_.assign(n + 1, T());  // + scratch
    if (prototype_)
      for (auto& d : data_) prototype_(d);
    hdr_.reset(new Header[n + 1]);
    slots_ = int(n);
    latest_.store(-1);
    writing_ = -1;
  }
  size_t slot_count() const override { return size_t(slots_); }

  // Writer side (one thread). Returns the buffer to fill; call commit() to publish it.
  T& begin_write() {
    if (writing_ < 0) {
      int latest = latest_.load(std::memory_order_relaxed);  // only the writer stores it
      writing_ = slots_;                                     // scratch unless a slot is free
      for (int k = 1; k <= slots_; ++k) {
        int i = (latest + k + slots_) % slots_;
        if (i != latest && hdr_[i].refs.load(std::memory_order_seq_cst) == 0) {
          writing_ = i;
          break;
        }
      }
    }
    return data_[writing_];
  }
  void commit(TimePoint stamp) {
    if (writing_ < 0) return;
    if (writing_ == slots_) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
    } else {
      Header& h = hdr_[writing_];
      h.seq = ++next_seq_;
      h.stamp = stamp;
      latest_.store(writing_, std::memory_order_seq_cst);
      last_seq_.store(h.seq, std::memory_order_release);
    }
    writing_ = -1;
  }
  // Configuration time: visit every buffer (e.g. to reserve capacity in all of them).
  void for_each_buffer(const std::function<void(T&)>& fn) {
    for (auto& d : data_) fn(d);
  }

  // Reader side (any thread). Empty until the first commit.
  BlackboardRead<T> read() const {
    for (;;) {
      int i = latest_.load(std::memory_order_seq_cst);
      if (i < 0) return {};
      hdr_[i].refs.fetch_add(1, std::memory_order_seq_cst);
      if (latest_.load(std::memory_order_seq_cst) == i) return BlackboardRead<T>(this, i);
      hdr_[i].refs.fetch_sub(1, std::memory_order_seq_cst);
    }
  }

 private:
  friend class BlackboardRead<T>;
  struct Header {
    std::atomic<uint32_t> refs{0};
    uint64_t seq = 0;
    TimePoint stamp{0};
  };
  std::function<void(T&)> prototype_;
  std::vector<T> data_;
  std::unique_ptr<Header[]> hdr_;
  int slots_ = 0;
  std::atomic<int> latest_{-1};
  int writing_ = -1;
  uint64_t next_seq_ = 0;
};

// ---- module-side ports -----------------------------------------------------------------

class BlackboardPortBase {
 public:
  BlackboardPortBase(Module* owner, std::string port, std::type_index type, bool writer,
                     bool required, std::string description);
  virtual ~BlackboardPortBase() = default;
  BlackboardPortBase(const BlackboardPortBase&) = delete;
  BlackboardPortBase& operator=(const BlackboardPortBase&) = delete;

  const std::string& name() const { return name_; }     // the port name; default board name too
  std::type_index type() const { return type_; }
  bool is_writer() const { return writer_; }
  bool required() const { return required_; }           // unbound required ports are config errors
  const std::string& description() const { return description_; }
  BlackboardBase* board() const { return board_; }      // nullptr until bound (optional ports: maybe never)
  bool connected() const { return board_ != nullptr; }
  void bind(BlackboardBase* b) { board_ = b; }          // by the Part at build time
  // A writer port that a library adds for the user (a subscription's board, say) can say who
  // it is and where the user asked for it, so that a second writer of the board is reported
  // there: "<who>: blackboard 'b' already has a writer, <other>; a blackboard has one writer<advice>".
  struct WriterOrigin {
    std::string who;
    SourceLocation where;
    std::string advice;
  };
  void set_writer_origin(WriterOrigin o) { origin_ = std::move(o); }
  const WriterOrigin* writer_origin() const { return origin_.who.empty() ? nullptr : &origin_; }

 protected:
  Module* owner_;

 private:
  std::string name_;
  std::type_index type_;
  bool writer_;
  bool required_;
  std::string description_;
  BlackboardBase* board_ = nullptr;
  WriterOrigin origin_;
};

// Declared as a module member: BlackboardWriter<cv::Mat> out{this, "image", "left camera image"};
template <class T>
class BlackboardWriter : public BlackboardPortBase {
 public:
  BlackboardWriter(Module* owner, std::string port, std::string description = "", bool required = true)
      : BlackboardPortBase(owner, std::move(port), std::type_index(typeid(T)), true, required,
                           std::move(description)) {}
  // Real-time safe: the preallocated buffer to fill (the same one until commit()).
  T& begin_write() { return typed()->begin_write(); }
  // Real-time safe: publishes the filled buffer stamped with the cycle time (or `stamp`).
  void commit() { typed()->commit(module_now(owner_)); }
  void commit(TimePoint stamp) { typed()->commit(stamp); }
  // configure(): visit every buffer, e.g. to reserve capacity so that the loop never allocates.
  void for_each_buffer(const std::function<void(T&)>& fn) { typed()->for_each_buffer(fn); }
  Blackboard<T>* typed() const { return static_cast<Blackboard<T>*>(board()); }
};

template <class T>
class BlackboardReader : public BlackboardPortBase {
 public:
  BlackboardReader(Module* owner, std::string port, std::string description = "", bool required = true)
      : BlackboardPortBase(owner, std::move(port), std::type_index(typeid(T)), false, required,
                           std::move(description)) {}
  // Real-time safe: pins the newest version (empty before the first commit or when unbound).
  BlackboardRead<T> read() const {
    return connected() ? typed()->read() : BlackboardRead<T>();
  }
  // Real-time safe: the newest sequence number without pinning (0 = nothing yet).
  uint64_t latest_sequence() const { return connected() ? board()->sequence() : 0; }
  Blackboard<T>* typed() const { return static_cast<Blackboard<T>*>(board()); }
};

// Options of a blackboard declared in a config (`{type: image, width: 640}`), as text.
struct BlackboardOptions {
  std::map<std::string, std::string> values;
  std::map<std::string, SourceLocation> where;
  SourceLocation board_where;
  // Takes an option (removing it); `fallback` when absent.
  std::string take(const std::string& key, const std::string& fallback);
  double take_number(const std::string& key, double fallback);
  // Throws ConfigError naming the first option not taken.
  void reject_unknown(const std::string& board_name, const std::vector<std::string>& known) const;
};

}  // namespace mca
