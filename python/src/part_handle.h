// The Part as the Python binding holds it: loading with the command line's rules, stepping
// on the simulated clock in chunks (the GIL released while C++ runs cycles, Ctrl-C seen
// between chunks), element lookups cached by path, and the traces it feeds. No behaviour of
// its own: everything is the Part API (mca/part.h).
#pragma once
#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "mca/part.h"
#include "trace.h"

namespace mca::py {

namespace pyb = pybind11;

// Raised for configuration errors (file:line:column: message), parameter refusals.
struct Exceptions {
  pyb::object config_error, parameter_error;
};
Exceptions& exceptions();

class PartHandle {
 public:
  // `source` is a file path, or YAML text when it holds a newline (named "<yaml>" in messages,
  // its relative paths taken against the current directory). Throws ConfigError.
  PartHandle(const std::string& source, bool sim_clock, const std::vector<std::string>& sets,
             const std::vector<std::string>& plugins);
  ~PartHandle();

  Part& part() { return *part_; }
  bool has_python_modules() const { return python_modules_; }

  void start();
  void stop();
  void run_for(double seconds);
  void run_cycles(uint64_t n, const std::string& loop);
  bool run_until(const pyb::function& predicate, double timeout, const std::string& loop);

  double get(const std::string& element_path);
  std::shared_ptr<TraceData> record(const std::vector<std::string>& specs, size_t capacity);
  void drain_traces();

 private:
  Duration fastest_period(const std::string& loop) const;
  void check_real_clock_allowed() const;
  void unblock_stop_signals();
  template <class F>
  void step(F&& run_chunk, uint64_t chunks);  // runs chunks, checking signals between them

  std::unique_ptr<Part> part_;
  bool python_modules_ = false;
  std::unordered_map<std::string, const double*> elements_;
  std::vector<std::shared_ptr<TraceData>> traces_;
};

}  // namespace mca::py
