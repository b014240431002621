// control.Pid: PID position controller with velocity feed-forward, output limit and
// anti-windup. Measured position/rate arrive on SI, setpoint/rate on CI, the command
// leaves on CO.
#pragma once
#include "mca/module.h"

namespace mca::control {

class Pid : public Module {
 public:
  SiElement measured{this, "measured", "", 0, "measured value"};
  SiElement measured_rate{this, "measured_rate", "1/s", 0, "measured rate"};
  CiElement setpoint{this, "setpoint", "", 0, "desired value"};
  CiElement setpoint_rate{this, "setpoint_rate", "1/s", 0, "desired rate (feed-forward)"};
  CoElement output{this, "output", "", 0, "command"};
  CoElement error{this, "error", "", 0, "setpoint - measured"};

  void start() override;
  void control() override;
  void report(std::ostream& out) const override;

  Parameter<double> kp{this, "kp", 1.0, ParamInfo().min(0).unit("out/in").describe("proportional gain").runtime()};
  Parameter<double> ki{this, "ki", 0.0, ParamInfo().min(0).unit("out/(in s)").describe("integral gain").runtime()};
  Parameter<double> kd{this, "kd", 0.0, ParamInfo().min(0).unit("out s/in").describe("derivative gain on the rate error").runtime()};
  Parameter<double> output_limit{this, "output_limit", 1e9, ParamInfo().min(0).describe("|output| is clamped to this").runtime()};

 private:
  double integral_ = 0;
  double sum_sq_ = 0, max_abs_ = 0;
  uint64_t samples_ = 0;
};

}  // namespace mca::control
