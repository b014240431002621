// The end-of-run summary: per loop cycles, overruns and wake-up latency; per module hook
// times and faults; the modules' I/O health; dropped blackboard writes; the start warnings.
#include <functional>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "mca/part.h"

namespace mca {

static std::string us(int64_t ns) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << double(ns) / 1000.0;
  return s.str();
}

void Part::print_summary(std::ostream& out) const {
  out << "=== part '" << name_ << "' summary (" << (sim_clock_ ? "simulated clock" : "real clock") << ") ===\n";
  out << std::left << std::setw(12) << "loop" << std::right << std::setw(10) << "period" << std::setw(10) << "cycles"
      << std::setw(10) << "overruns" << std::setw(9) << "missed" << std::setw(12) << "late max"
      << std::setw(11) << "wake p50" << std::setw(11) << "wake p99" << std::setw(11) << "wake max" << "\n";
  for (const auto& l : loops_) {
    const LoopStats& s = l->stats();
    out << std::left << std::setw(12) << l->name() << std::right << std::setw(10) << format_duration(l->config().period)
        << std::setw(10) << s.cycles << std::setw(10) << s.overruns << std::setw(9) << s.missed_periods;
    if (sim_clock_) {
      out << std::setw(12) << "-" << std::setw(11) << "-" << std::setw(11) << "-" << std::setw(11) << "-";
    } else {
      out << std::setw(10) << us(s.max_lateness_ns) << "us" << std::setw(9) << us(s.wakeup.quantile(0.5)) << "us"
          << std::setw(9) << us(s.wakeup.quantile(0.99)) << "us" << std::setw(9) << us(s.wakeup.max()) << "us";
    }
    out << (l->faulted() ? "  FAULTED (too many consecutive overruns)" : "") << "\n";
  }
  size_t cross = 0;
  for (const auto& e : edge_infos_) cross += e.cross_loop;
  out << "edges: " << edge_infos_.size() << " (" << cross << " cross-loop through mailboxes)\n";
  out << std::left << std::setw(34) << "module" << std::setw(22) << "type" << std::right << std::setw(13)
      << "sense mean" << std::setw(12) << "sense max" << std::setw(13) << "control mean" << std::setw(12)
      << "control max" << std::setw(8) << "faults" << "\n";
  std::function<void(const Module&)> row = [&](const Module& m) {
    if (auto* g = dynamic_cast<const Group*>(&m)) {
      for (const auto& c : g->children()) row(*c);
      return;
    }
    const ModuleStats& s = m.stats();
    auto mean = [](const HookStats& h) { return h.timed ? us(h.total_ns() / int64_t(h.timed)) + "us" : std::string("-"); };
    auto mx = [](const HookStats& h) { return h.timed ? us(h.max_ns()) + "us" : std::string("-"); };
    out << std::left << std::setw(34) << m.path() << std::setw(22) << m.type_name() << std::right << std::setw(13)
        << mean(s.sense) << std::setw(12) << mx(s.sense) << std::setw(13) << mean(s.control) << std::setw(12)
        << mx(s.control) << std::setw(8) << s.faults << "\n";
    if (s.faults) out << "    last fault: " << s.last_fault << "\n";
  };
  row(root_);
  // I/O health: drivers' link counters, writers' failed writes (Module::health)
  bool health_header = false;
  std::function<void(const Module&)> health = [&](const Module& m) {
    if (auto* g = dynamic_cast<const Group*>(&m)) {
      for (const auto& c : g->children()) health(*c);
      return;
    }
    std::ostringstream h;
    m.health(h);
    if (h.str().empty()) return;
    if (!health_header) out << "i/o health:\n";
    health_header = true;
    out << "  " << m.path() << ": " << h.str() << "\n";
  };
  health(root_);
  for (const auto& kv : boards_)
    if (kv.second->dropped_writes())
      out << "blackboard '" << kv.first << "': " << kv.second->dropped_writes() << " writes dropped (readers held every slot)\n";
  if (!rt_warning_.empty()) out << "note: " << rt_warning_ << "\n";
}

}  // namespace mca
