// Mock modules for the framework tests: sources, pass-throughs and recorders that log the
// order of their hook calls and the values they saw.
#pragma once
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "mca/module.h"

namespace mca::test {

struct Log {
  std::vector<std::string> events;
  void add(const std::string& s) { events.push_back(s); }
};

// SI -> SO (adds `offset` to every element) in sense(); CI -> CO likewise in control().
// Records its calls in `log` when given one.
class Pass : public Module {
 public:
  explicit Pass(Log* log = nullptr, size_t n = 1, double offset = 0.0, bool record = true)
      : in_s(this, "x", n), out_s(this, "x", n), in_c(this, "x", n), out_c(this, "x", n),
        log_(log), offset_(offset), record_(record) {}
  void sense() override {
    if (log_) log_->add(name() + ".sense");
    if (record_) sense_changed.push_back(sensor_input_changed());
    for (size_t i = 0; i < in_s.size(); ++i) out_s.set(i, in_s[i] + offset_);
  }
  void control() override {
    if (log_) log_->add(name() + ".control");
    if (record_) control_changed.push_back(controller_input_changed());
    for (size_t i = 0; i < in_c.size(); ++i) out_c.set(i, in_c[i] + offset_);
  }
  SiBlock in_s;
  SoBlock out_s;
  CiBlock in_c;
  CoBlock out_c;
  std::vector<bool> sense_changed, control_changed;

 private:
  Log* log_;
  double offset_;
  bool record_;
};

// Writes the cycle number (plus `base`) to so.value and co.value every cycle.
class Counter : public Module {
 public:
  explicit Counter(double base = 0.0) : base_(base) {}
  void sense() override { so_value.set(base_ + double(cycle())); }
  void control() override { co_value.set(base_ + double(cycle())); }
  SoElement so_value{this, "value"};
  CoElement co_value{this, "value"};

 private:
  double base_;
};

// Records what arrives on si[0] and ci[0] each cycle, with the time.
class Recorder : public Module {
 public:
  explicit Recorder(size_t n = 1) : in_s(this, "x", n, "", -1.0), in_c(this, "x", n, "", -1.0) {}
  void sense() override {
    si_values.push_back(std::vector<double>(in_s.data(), in_s.data() + in_s.size()));
    times.push_back(now());
  }
  void control() override { ci_values.push_back(std::vector<double>(in_c.data(), in_c.data() + in_c.size())); }
  SiBlock in_s;
  CiBlock in_c;
  std::vector<std::vector<double>> si_values, ci_values;
  std::vector<TimePoint> times;
};

}  // namespace mca::test
