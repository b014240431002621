// control.Trajectory: time-optimal trapezoidal profile toward the target on CI, bounded
// by max_velocity and max_acceleration; position/velocity/acceleration setpoints on CO.
#pragma once
#include "mca/module.h"

namespace mca::control {

class Trajectory : public Module {
 public:
  CiElement target{this, "target", "", 0, "where to go"};
  CoElement position{this, "position", "", 0, "position setpoint"};
  CoElement velocity{this, "velocity", "1/s", 0, "velocity setpoint"};
  CoElement acceleration{this, "acceleration", "1/s^2", 0, "acceleration setpoint"};

  void start() override;
  void control() override;

  Parameter<double> max_velocity{this, "max_velocity", 1.0, ParamInfo().min(1e-9).unit("1/s").describe("velocity bound").runtime()};
  Parameter<double> max_acceleration{this, "max_acceleration", 1.0, ParamInfo().min(1e-9).unit("1/s^2").describe("acceleration bound").runtime()};
  Parameter<double> initial_position{this, "initial_position", 0.0, ParamInfo().describe("setpoint at start")};

 private:
  double pos_ = 0, vel_ = 0;
};

}  // namespace mca::control
