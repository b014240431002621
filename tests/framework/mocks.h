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
      : log_(log), offset_(offset), record_(record) {
    std::vector<ElementSpec> e;
    for (size_t i = 0; i < n; ++i) e.push_back({"x" + std::to_string(i), "", 0.0, ""});
    declare(VectorKind::kSI, e);
    declare(VectorKind::kSO, e);
    declare(VectorKind::kCI, e);
    declare(VectorKind::kCO, e);
  }
  void sense() override {
    if (log_) log_->add(name() + ".sense");
    if (record_) sense_changed.push_back(sensor_input_changed());
    for (size_t i = 0; i < si().size(); ++i) so().set(i, si()[i] + offset_);
  }
  void control() override {
    if (log_) log_->add(name() + ".control");
    if (record_) control_changed.push_back(controller_input_changed());
    for (size_t i = 0; i < ci().size(); ++i) co().set(i, ci()[i] + offset_);
  }
  std::vector<bool> sense_changed, control_changed;

 private:
  Log* log_;
  double offset_;
  bool record_;
};

// Writes the cycle number (plus `base`) to so.value and co.value every cycle.
class Counter : public Module {
 public:
  explicit Counter(double base = 0.0) : base_(base) {
    declare(VectorKind::kSO, {{"value", "", 0, ""}});
    declare(VectorKind::kCO, {{"value", "", 0, ""}});
  }
  void sense() override { so().set(0, base_ + double(cycle())); }
  void control() override { co().set(0, base_ + double(cycle())); }

 private:
  double base_;
};

// Records what arrives on si[0] and ci[0] each cycle, with the time.
class Recorder : public Module {
 public:
  explicit Recorder(size_t n = 1) {
    std::vector<ElementSpec> e;
    for (size_t i = 0; i < n; ++i) e.push_back({"x" + std::to_string(i), "", -1.0, ""});
    declare(VectorKind::kSI, e);
    declare(VectorKind::kCI, e);
  }
  void sense() override {
    std::vector<double> v(si().data(), si().data() + si().size());
    si_values.push_back(v);
    times.push_back(now());
  }
  void control() override { ci_values.push_back(std::vector<double>(ci().data(), ci().data() + ci().size())); }
  std::vector<std::vector<double>> si_values, ci_values;
  std::vector<TimePoint> times;
};

}  // namespace mca::test
