// control.Trajectory: time-optimal trapezoidal profile toward the target on CI, bounded
// by max_velocity and max_acceleration; position/velocity/acceleration setpoints on CO.
#pragma once
#include "mca/module.h"

namespace mca::control {

class Trajectory : public Module {
 public:
  enum CI : size_t { kTarget };
  enum CO : size_t { kPosition, kVelocity, kAcceleration };

  Trajectory();
  void start() override;
  void control() override;

  Parameter<double> max_velocity{this, "max_velocity", 1.0, ParamInfo().min(1e-9).unit("1/s").describe("velocity bound").runtime()};
  Parameter<double> max_acceleration{this, "max_acceleration", 1.0, ParamInfo().min(1e-9).unit("1/s^2").describe("acceleration bound").runtime()};
  Parameter<double> initial_position{this, "initial_position", 0.0, ParamInfo().describe("setpoint at start")};

 private:
  double pos_ = 0, vel_ = 0;
};

}  // namespace mca::control
