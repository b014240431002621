// control.Waypoints: steps through a list of targets, holding each for `dwell` seconds;
// at the end it loops or holds the last target.
#pragma once
#include <vector>

#include "mca/module.h"

namespace mca::control {

class Waypoints : public Module {
 public:
  SoElement index{this, "index", "", 0, "index of the current target"};
  CoElement target{this, "target", "", 0, "current target"};
  enum class Mode { kLoop, kHold };

  void configure() override;
  void start() override;
  void sense() override;
  void control() override;

  Parameter<std::string> targets{this, "targets", "0", ParamInfo().describe("comma-separated targets, e.g. \"0, 0.5, -0.3\"")};
  Parameter<double> dwell{this, "dwell", 1.0, ParamInfo().min(1e-6).unit("s").describe("time at each target").runtime()};
  EnumParameter<Mode> mode{this, "mode", Mode::kLoop, {{"loop", Mode::kLoop}, {"hold", Mode::kHold}},
                           ParamInfo().describe("after the last target: start over, or stay").runtime()};

 private:
  std::vector<double> list_;
  size_t index_ = 0;
  TimePoint since_{0};
};

}  // namespace mca::control
