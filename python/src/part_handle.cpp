// The Part as the binding holds it (part_handle.h).
#include "part_handle.h"

#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "mca/config.h"
#include "mca/registry.h"
#include "py_module.h"

namespace mca::py {

namespace {

constexpr Duration kChunk = std::chrono::milliseconds(100);  // virtual time between signal checks
constexpr Duration kRealChunk = std::chrono::milliseconds(20);  // real time between signal checks

bool any_python_module(const Module& m) {
  if (is_python_module(m)) return true;
  if (auto* g = dynamic_cast<const Group*>(&m))
    for (const auto& c : g->children())
      if (any_python_module(*c)) return true;
  return false;
}

Duration seconds_to_duration(double s, const char* what) {
  if (!(s >= 0) || !std::isfinite(s)) throw pyb::value_error(std::string(what) + " must be a finite number of seconds >= 0");
  return Duration(int64_t(std::llround(s * 1e9)));
}

}  // namespace

Exceptions& exceptions() {
  static Exceptions e;
  return e;
}

PartHandle::PartHandle(const std::string& source, bool sim_clock, const std::vector<std::string>& sets,
                       const std::vector<std::string>& plugins) {
  for (const auto& p : plugins) {
    try {
      load_plugin(p);
    } catch (const std::exception& e) {
      throw ConfigError(SourceLocation{"plugin " + p, 0, 0}, e.what());
    }
  }
  LoadOptions lo;
  lo.sets = sets;
  const bool text = source.find('\n') != std::string::npos;
  if (text) lo.text = &source;
  part_ = load_part(text ? "<yaml>" : source, lo);
  part_->use_sim_clock(sim_clock);
  python_modules_ = any_python_module(part_->root());
}

PartHandle::~PartHandle() {
  try {
    if (part_ && part_->running()) {
      pyb::gil_scoped_release release;
      part_->stop();
    }
  } catch (const std::exception&) {
    // a destructor says nothing; stop() reported its faults already
  }
  drain_traces();
  for (auto& t : traces_) t->observer = nullptr, t->detached = true;
}

void PartHandle::check_real_clock_allowed() const {
  if (!part_->sim_clock() && python_modules_)
    throw std::logic_error(
        "this part has Python modules, which run on the simulated clock only (the interpreter cannot hold a "
        "real-time loop's deadlines); load it with sim_clock=True");
}

// Part::start() blocks the stop signals in the calling thread on the real clock, so that the
// loop threads it makes inherit the mask. The interpreter's thread takes them again, so that
// Ctrl-C raises KeyboardInterrupt as usual (the loop threads keep them blocked).
void PartHandle::unblock_stop_signals() {
  if (part_->sim_clock()) return;
  sigset_t set = Part::stop_signals();
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
}

void PartHandle::start() {
  if (part_->running()) return;
  check_real_clock_allowed();
  part_->start();
  unblock_stop_signals();
}

void PartHandle::stop() {
  if (!part_->running()) return;
  {
    pyb::gil_scoped_release release;
    part_->stop();
  }
  drain_traces();
}

template <class F>
void PartHandle::step(F&& run_chunk, uint64_t chunks) {
  start();
  for (uint64_t i = 0; i < chunks; ++i) {
    if (python_modules_) {
      run_chunk(i);  // the Python modules are called with the GIL held
    } else {
      pyb::gil_scoped_release release;
      run_chunk(i);
    }
    if (!part_->sim_clock()) drain_traces();  // (the simulated clock drains after every cycle)
    if (PyErr_CheckSignals() != 0) {
      if (!part_->sim_clock()) stop();
      throw pyb::error_already_set();
    }
  }
}

void PartHandle::run_for(double seconds) {
  const Duration d = seconds_to_duration(seconds, "run_for()");
  const Duration chunk = part_->sim_clock() ? kChunk : kRealChunk;
  const uint64_t chunks = uint64_t((d + chunk - Duration(1)) / chunk);
  if (!part_->sim_clock()) {
    const TimePoint end = monotonic_now() + d;
    step([&](uint64_t) {
      const Duration left = end - monotonic_now();
      if (left > Duration(0)) std::this_thread::sleep_for(std::min(left, chunk));
    }, chunks);
    return;
  }
  step([&](uint64_t i) { part_->run_for(std::min(chunk, d - chunk * int64_t(i))); }, chunks);
}

Duration PartHandle::fastest_period(const std::string& loop) const {
  if (!loop.empty()) {
    if (Loop* l = part_->loop(loop)) return l->config().period;
    part_->run_cycles(0, loop);  // the framework's message for an unknown loop
  }
  Duration fastest = part_->loops().front()->config().period;
  for (const auto& l : part_->loops()) fastest = std::min(fastest, l->config().period);
  return fastest;
}

void PartHandle::run_cycles(uint64_t n, const std::string& loop) {
  if (!part_->sim_clock()) throw std::logic_error("run_cycles() steps the simulated clock; on the real clock use run_for()");
  const uint64_t per_chunk = uint64_t(std::max<int64_t>(1, kChunk / fastest_period(loop)));
  const uint64_t chunks = (n + per_chunk - 1) / per_chunk;
  step([&](uint64_t i) { part_->run_cycles(std::min(per_chunk, n - i * per_chunk), loop); }, chunks);
}

bool PartHandle::run_until(const pyb::function& predicate, double timeout, const std::string& loop) {
  if (!part_->sim_clock()) throw std::logic_error("run_until() steps the simulated clock; on the real clock use run_for()");
  const Duration limit = seconds_to_duration(timeout, "run_until(timeout=)");
  start();
  const TimePoint end = part_->sim_now() + limit;
  const pyb::object self = pyb::cast(this);  // the Python object that holds this part
  while (part_->sim_now() < end) {
    part_->run_cycles(1, loop);  // one cycle of the loop with the predicate held: the GIL stays
    drain_traces();
    if (pyb::cast<bool>(predicate(self))) return true;
    if (PyErr_CheckSignals() != 0) throw pyb::error_already_set();
  }
  return false;
}

double PartHandle::get(const std::string& element_path) {
  auto it = elements_.find(element_path);
  if (it == elements_.end()) it = elements_.emplace(element_path, part_->element(element_path)).first;
  return *it->second;
}

std::shared_ptr<TraceData> PartHandle::record(const std::vector<std::string>& specs, size_t capacity) {
  auto t = py::record(*part_, specs, capacity);
  traces_.push_back(t);
  return t;
}

void PartHandle::drain_traces() {
  for (auto& t : traces_) t->drain();
}

}  // namespace mca::py
