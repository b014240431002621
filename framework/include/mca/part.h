// Part: a set of loops running top-level groups, with blackboards and the edges between
// groups. Build it from a YAML config (mca/config.h) or in code:
//
//   mca::Part part("demo");
//   part.add_loop("fast", {std::chrono::milliseconds(1)});
//   auto& g = part.add_group("axis", "fast");
//   g.add<Pid>("pid"); g.add<Plant>("plant");
//   g.connect("plant.so.position", "pid.si.position");
//   part.build();                      // validates, configures, orders; throws ConfigError
//   part.use_sim_clock(true);
//   part.start(); part.run_for(std::chrono::seconds(1)); part.stop();
//
// With the simulated clock everything runs in the calling thread, deterministically:
// run_for() interleaves the loops by their periods in virtual time. With the real clock
// every loop is a thread; run_for() sleeps while they run; run_until_signal() waits for
// SIGINT/SIGTERM.
#pragma once
#include <signal.h>

#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <typeindex>
#include <vector>

#include "mca/blackboard.h"
#include "mca/edge.h"
#include "mca/group.h"
#include "mca/loop.h"
#include "mca/observer.h"
#include "mca/status.h"

namespace mca {

class Registry;

// What a feature library keeps on a part (the settings its config section read, say): one
// slot per C++ type, made on first use (Part::extension<T>()).
struct PartExtension {
  virtual ~PartExtension() = default;
};

class Part {
 public:
  explicit Part(std::string name = "part");
  ~Part();
  Part(const Part&) = delete;
  Part& operator=(const Part&) = delete;

  const std::string& name() const { return name_; }

  // ---- building ---------------------------------------------------------------------
  Loop& add_loop(const std::string& name, LoopConfig config);
  Group& add_group(const std::string& name, const std::string& loop, const SourceLocation& where = {});
  void add_blackboard(std::unique_ptr<BlackboardBase> board);
  // Binds a module's blackboard port to a board (default: the board named like the port).
  void bind_blackboard(const std::string& module_path, const std::string& port,
                       const std::string& board, const SourceLocation& where = {});
  void connect(EdgeSpec spec) { root_.connect(std::move(spec)); }  // paths from the part root
  void connect(const std::string& from, const std::string& to) { root_.connect(from, to); }
  // Sets a parameter before build() ("group.module.param"); static and runtime alike.
  // Relative paths in the value are taken against `base_dir` ("" = the current directory;
  // the loader passes the directory of the config file that sets it).
  void set_initial_parameter(const std::string& path, const std::string& value,
                             const SourceLocation& where = {}, const std::string& base_dir = "");
  void request_realtime(bool on) { realtime_ = on; }
  // The module, blackboard and section types the part is built from: the process-wide
  // registry (Registry::instance()) unless the loader was given another (LoadOptions).
  void use_registry(const Registry& r) { registry_ = &r; }
  const Registry& registry() const;
  // The extension slot of type T (a PartExtension), default-made on first use.
  template <class T>
  T& extension();
  // The slot of type T, or nullptr when nobody made it.
  template <class T>
  const T* find_extension() const;
  // The slot of type T, or `fallback` when nobody made it.
  template <class T>
  const T& extension_or(const T& fallback) const {
    const T* e = find_extension<T>();
    return e ? *e : fallback;
  }
  void use_sim_clock(bool on) { sim_clock_ = on; }
  bool sim_clock() const { return sim_clock_; }

  // Validates, binds blackboards, configures every module, resolves edges and orders
  // every group. Throws ConfigError with the full diagnostic; the part is unusable then.
  void build();
  bool built() const { return built_; }

  // ---- running ------------------------------------------------------------------------
  void start();
  void stop();
  bool running() const { return running_; }
  void run_for(Duration d);
  // Simulated clock, headless stepping: runs until `loop` (default: the fastest) has done `k`
  // more cycles, the other loops interleaved by their periods as in run_for(); afterwards
  // sim_now() is the time of that loop's last cycle. Throws std::logic_error on the real
  // clock and ConfigError for an unknown loop.
  void run_cycles(uint64_t k, const std::string& loop = "");
  // Real clock: runs until SIGINT/SIGTERM/SIGHUP, a faulted loop, or `limit` (0 = none).
  // Returns true when stopped by a signal or the limit, false when a loop faulted; `signal`
  // (optional) receives the signal number, or 0. Module faults are printed from here.
  bool run_until_signal(Duration limit = Duration(0), int* signal = nullptr);
  // The signals a part stops on: SIGINT, SIGTERM, SIGHUP. start() blocks them in the calling
  // thread before any module or loop thread exists, so only the waiting thread receives them.
  static sigset_t stop_signals();
  TimePoint sim_now() const { return sim_now_; }

  // ---- interaction (any thread) --------------------------------------------------------
  // Parameter change: before start applied at once; while running queued to the module's
  // loop and applied at its next cycle boundary. An error says why it was refused.
  Status set_parameter(const std::string& path, const std::string& value);
  // Writes an input element ("g.m.ci.target") at the next cycle boundary (before start: at
  // once). An error says why it was refused.
  Status set_value(const std::string& element_path, double value);
  // Snapshots of the named elements after every cycle of `loop`.
  Observer& observe(const std::string& loop, const std::vector<std::string>& elements,
                    size_t capacity = 4096);
  // Any tap (channel taps of a recorder, say) after every cycle of `loop`; the part owns it.
  // Before start (under the simulated clock: any time between run_for calls).
  Tap& add_tap(const std::string& loop, std::unique_ptr<Tap> tap);
  // Simulated clock only: `fn` runs on the calling thread after every cycle, so that a tool
  // consumes its taps in step with virtual time and a simulated run stays deterministic
  // (nothing is dropped for want of a consumer thread). Ignored on the real clock.
  void add_sim_consumer(std::function<void()> fn) { sim_consumers_.push_back(std::move(fn)); }

  // ---- introspection -------------------------------------------------------------------
  Group& root() { return root_; }
  const Group& root() const { return root_; }
  Module* find(const std::string& path) const;  // "group.sub.module"
  Module& get(const std::string& path) const;   // throws ConfigError listing names
  const double* element(const std::string& element_path) const;  // "g.m.so.x"; throws
  Loop* loop(const std::string& name) const;
  const std::vector<std::unique_ptr<Loop>>& loops() const { return loops_; }
  Loop* loop_of(const Module& m) const;
  const std::vector<EdgeInfo>& edges() const { return edge_infos_; }
  const std::map<std::string, std::unique_ptr<BlackboardBase>>& blackboards() const { return boards_; }
  BlackboardBase* blackboard(const std::string& name) const;
  template <class T>
  Blackboard<T>& blackboard_as(const std::string& name) const;
  // Warnings of start(), one line: real time not permitted, modules that need real I/O under
  // the simulated clock.
  std::string rt_warning() const { return rt_warning_; }
  bool any_loop_faulted() const;
  // For the part's helper threads (live server, recorder, remote-edge publishing), called on
  // the thread itself: keeps it off the CPUs that loops are pinned to (a loop's `cpu:`), so
  // that a pinned loop has its CPU to itself. Does nothing when no loop is pinned or when the
  // loops' CPUs are all the thread may use. Returns the CPUs it left, e.g. "0" ("" if none).
  std::string keep_thread_off_loop_cpus() const;

  // Cycles, overruns, wake-up latency p50/p99/max per loop; time and faults per module.
  void print_summary(std::ostream& out) const;

 private:
  struct Binding {
    std::string module, port, board;
    SourceLocation where;
  };
  struct InitialParameter {
    std::string path, value;
    SourceLocation where;
    std::string base_dir;
  };
  void bind_all();                // part_graph.cpp
  void resolve_edges(Group& g);   // part_graph.cpp
  void order_groups();            // part_order.cpp
  void print_fault_reports();     // part_run.cpp: pending module fault reports, off the loop threads
  std::string loop_names() const;  // "fast, slow" for messages

  std::string name_;
  // Before root_, so destroyed after it: the loops own the arenas that hold the modules' values.
  std::vector<std::unique_ptr<Loop>> loops_;
  Group root_;
  std::map<std::string, std::string> group_loop_;  // top-level group -> loop
  std::map<std::string, std::unique_ptr<BlackboardBase>> boards_;
  std::vector<Binding> bindings_;
  std::vector<InitialParameter> initial_params_;
  std::vector<std::unique_ptr<EdgeCopy>> copies_;
  std::vector<EdgeInfo> edge_infos_;
  std::map<std::pair<const DataVector*, uint32_t>, const EdgeSpec*> written_;  // input element -> its edge
  std::vector<std::unique_ptr<Tap>> observers_;
  std::vector<std::function<void()>> sim_consumers_;
  std::vector<TimePoint> sim_next_;
  TimePoint sim_now_{0};
  bool sim_clock_ = false;
  bool realtime_ = false;
  bool built_ = false;
  bool running_ = false;
  std::string rt_warning_;
  std::map<std::type_index, std::unique_ptr<PartExtension>> extensions_;
  const Registry* registry_ = nullptr;  // nullptr: Registry::instance()
  std::vector<Module*> modules_;   // every module but the root, for the fault reports (start())
  uint64_t fault_reports_seen_ = ~uint64_t(0);
  sigset_t saved_mask_;
  bool mask_saved_ = false;
};

template <class T>
T& Part::extension() {
  static_assert(std::is_base_of_v<PartExtension, T>, "an extension slot holds a PartExtension");
  auto& slot = extensions_[std::type_index(typeid(T))];
  if (!slot) slot = std::make_unique<T>();
  return static_cast<T&>(*slot);
}

template <class T>
const T* Part::find_extension() const {
  auto it = extensions_.find(std::type_index(typeid(T)));
  return it == extensions_.end() ? nullptr : static_cast<const T*>(it->second.get());
}

template <class T>
Blackboard<T>& Part::blackboard_as(const std::string& name) const {
  BlackboardBase* b = blackboard(name);
  if (!b || b->type() != std::type_index(typeid(T)))
    throw ConfigError("blackboard '" + name + "' does not exist or has another type");
  return static_cast<Blackboard<T>&>(*b);
}

}  // namespace mca
