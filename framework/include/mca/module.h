// Module: the unit of an MCA-style controller. Four data vectors (SI, SO, CI, CO),
// parameters and blackboard ports, all declared in the constructor (or in configure()
// when sizes depend on static parameters), and five hooks:
//
//   configure()  may allocate; parameters are set, blackboards are bound
//   start()      once before the first cycle
//   sense()      SI -> SO, every cycle (sensor data flows up)     -- real-time: no alloc/lock/block
//   control()    CI -> CO, every cycle (commands flow down)       -- real-time: no alloc/lock/block
//   stop()       once after the last cycle
//
// An exception thrown from sense()/control() is a module fault: it is caught, counted and
// reported with the module's path, the module's outputs are not propagated that cycle
// (downstream modules keep the last good values) and the part keeps running.
//
// Declare elements with handles (mca/element.h, included here), parameters with
// Parameter<T> (mca/parameter.h), blackboard access with BlackboardReader/Writer
// (mca/blackboard.h), all as members; register the type with MCA_REGISTER_MODULE
// (mca/registry.h). Unless marked otherwise, members are for configuration time and tools,
// not for sense()/control().
#pragma once
#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "mca/blackboard.h"
#include "mca/data_vector.h"
#include "mca/parameter.h"
#include "mca/time.h"

namespace mca {

class Group;
namespace detail {
struct ModuleState;  // the framework's side of a module (internal to the library)
}

// What a loop tells its modules about the current cycle.
struct CycleContext {
  TimePoint now{0};      // scheduled time of this cycle (virtual time under the simulated clock)
  Duration period{0};    // the loop's period
  uint64_t cycle = 0;    // cycle number, 0-based
  bool time_hooks = false;  // this cycle measures hook durations (LoopConfig::timing)
  // Timed cycles: when the previous timed hook ended (or the cycle began). One clock read per
  // hook: its end is the next one's start, so a hook's time includes the edge copies before it.
  mutable uint64_t mark = 0;  // in hook_ticks() (mca/time.h)
  bool simulated = false;  // virtual time: the part runs single-threaded and deterministically
  // The loop's count of filled fault report slots (its modules add to it; the part reads it).
  std::atomic<uint64_t>* fault_reports = nullptr;
};

struct HookStats {           // (every hook runs once per cycle of its loop)
  uint64_t timed = 0;       // calls whose duration was measured
  int64_t total_ticks = 0;  // over the timed calls, in hook_ticks() (mca/time.h)
  int64_t max_ticks = 0;
  // In nanoseconds (not on the loop thread: the first conversion may calibrate the clock).
  int64_t total_ns() const { return hook_ticks_to_ns(total_ticks); }
  int64_t max_ns() const { return hook_ticks_to_ns(max_ticks); }
  void add(int64_t ticks) {
    if (ticks < 0) ticks = 0;  // (a thread moved between CPUs whose counters differ slightly)
    ++timed;
    total_ticks += ticks;
    if (ticks > max_ticks) max_ticks = ticks;
  }
};

// The message of a fault, in fixed storage: recording it on the loop thread allocates nothing
// (longer messages are cut).
struct FaultText {
  static constexpr size_t kCapacity = 200;
  char text[kCapacity] = {};
  void assign(const char* s);                       // real-time safe: copies, cuts, terminates
  const char* c_str() const { return text; }
  std::string str() const { return text; }
  bool empty() const { return text[0] == 0; }
  size_t find(std::string_view what) const { return std::string_view(text).find(what); }
  bool operator==(std::string_view s) const { return std::string_view(text) == s; }
  bool operator!=(std::string_view s) const { return !(*this == s); }
};
std::ostream& operator<<(std::ostream& os, const FaultText& t);

struct ModuleStats {
  HookStats sense, control;  // durations of the timed sense()/control() calls
  uint64_t faults = 0;       // exceptions caught from sense()/control()
  FaultText last_fault;      // message of the most recent fault
};

class alignas(64) Module {
 public:
  Module();
  virtual ~Module();
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  // ---- identity (set when the module is added to a group) ----------------------------
  const std::string& name() const { return name_; }        // "features"
  const std::string& path() const { return path_; }        // "vision.features"
  const std::string& type_name() const { return type_name_; }  // "vision.ObjectFeatures"
  Group* parent() const { return parent_; }                // nullptr for the part's root
  virtual bool is_group() const { return false; }

  // ---- data vectors: generic, indexed access (real-time safe) -------------------------
  // Modules use their element handles; these serve generic code, groups and tools.
  DataVector& si() { return vec_[0]; }
  DataVector& so() { return vec_[1]; }
  DataVector& ci() { return vec_[2]; }
  DataVector& co() { return vec_[3]; }
  const DataVector& si() const { return vec_[0]; }
  const DataVector& so() const { return vec_[1]; }
  const DataVector& ci() const { return vec_[2]; }
  const DataVector& co() const { return vec_[3]; }
  DataVector& vec(VectorKind k) { return vec_[int(k)]; }
  const DataVector& vec(VectorKind k) const { return vec_[int(k)]; }
  // Whether new values arrived on SI / CI since this module's last sense() / control().
  bool sensor_input_changed() const { return si_changed_; }
  bool controller_input_changed() const { return ci_changed_; }

  // ---- time of the running cycle (real-time safe; 0 outside a cycle) ------------------
  TimePoint now() const { return ctx_ ? ctx_->now : TimePoint(0); }
  Duration period() const { return ctx_ ? ctx_->period : Duration(0); }
  double dt() const { return to_seconds(period()); }
  uint64_t cycle() const { return ctx_ ? ctx_->cycle : 0; }
  // True under the simulated clock: a module doing I/O may then work synchronously, so
  // that results do not depend on the speed of the machine.
  bool simulated_clock() const { return ctx_ && ctx_->simulated; }

  // ---- hooks --------------------------------------------------------------------------
  // After parameters are set and blackboards bound; may allocate, open files, size blocks.
  // Throw (ConfigError or any std::exception) to refuse the configuration.
  virtual void configure() {}
  // Once before the first cycle, on the thread that starts the part: reset state, start I/O.
  virtual void start() {}
  // Every cycle, sense phase: SI -> SO. Real-time: no allocation, lock or blocking call.
  virtual void sense() {}
  // Every cycle, control phase: CI -> CO. Real-time: no allocation, lock or blocking call.
  virtual void control() {}
  // Once after the last cycle, on the thread that stops the part: stop I/O, release.
  virtual void stop() {}
  // Optional end-of-run report a part prints after its summary (e.g. a results table).
  virtual void report(std::ostream& /*out*/) const {}
  // Optional I/O health for the summary, one line without the module's path, e.g.
  // "frames 1200, crc errors 0, timeouts 1" (drivers: counters of the link; writers: failed
  // writes). Called after the run, or from another thread while it runs (read atomics).
  virtual void health(std::ostream& /*out*/) const {}
  // True for a module that talks to real hardware or a device in real time (a driver with its
  // own I/O thread): under the simulated clock it sees only what arrives in real time, so the
  // part warns once at start.
  virtual bool needs_real_time_io() const { return false; }

  // ---- introspection --------------------------------------------------------------------
  const std::vector<ParameterBase*>& parameters() const { return params_; }  // declaration order
  ParameterBase* find_parameter(std::string_view name) const;               // nullptr if none
  std::string parameter_names() const;                                      // "a, b" for messages
  const std::vector<BlackboardPortBase*>& blackboard_ports() const { return ports_; }
  BlackboardPortBase* find_port(std::string_view name) const;               // nullptr if none
  // Hook times and faults; written by the module's loop, read them after the run or racily.
  const ModuleStats& stats() const;

 protected:
  // Generic declaration of a whole vector (code whose layout is data, e.g. test mocks);
  // modules declare their elements with handles (mca/element.h) instead.
  void declare(VectorKind k, std::vector<ElementSpec> elements) { vec(k).declare(std::move(elements)); }

 private:
  // The framework's side of a module (its scheduler state and the routines that set it up)
  // lives in the library, not in this header; that type is its only way in.
  friend struct detail::ModuleState;

  // Hot in the loop, in the object's first cache lines (the object is 64-byte aligned): the
  // vtable pointer, the context, the input flags and the vectors' values pointers and changed
  // flags; a sense step touches the first line only (SI and SO), a control step the second.
  const CycleContext* ctx_ = nullptr;
  bool si_changed_ = false;
  bool ci_changed_ = false;
  DataVector vec_[kVectorKinds];
  std::unique_ptr<detail::ModuleState> state_;  // the scheduler's: edges, plan, stats, faults
  std::string name_, path_, type_name_;
  Group* parent_ = nullptr;
  std::vector<ParameterBase*> params_;
  std::vector<BlackboardPortBase*> ports_;
};

}  // namespace mca

#include "mca/element.h"  // element handles: what modules declare their vectors with
