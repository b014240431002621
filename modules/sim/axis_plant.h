// sim.Axis1D: a simulated 1-D axis (a mass with viscous damping and an optional
// position-dependent spring), the mock plant of the example part. Force on CI is
// integrated over each period in control(); sense() publishes the state on SO.
#pragma once
#include "mca/module.h"

namespace mca::sim {

class AxisPlant : public Module {
 public:
  CiElement force{this, "force", "N", 0, "applied force"};
  SoElement position_out{this, "position", "m", 0, "axis position"};
  SoElement velocity_out{this, "velocity", "m/s", 0, "axis velocity"};

  void start() override;
  void sense() override;
  void control() override;

  Parameter<double> mass{this, "mass", 1.0, ParamInfo().range(1e-6, 1e6).unit("kg").describe("moving mass").runtime()};
  Parameter<double> damping{this, "damping", 0.0, ParamInfo().min(0).unit("N s/m").describe("viscous damping").runtime()};
  Parameter<double> stiffness{this, "stiffness", 0.0, ParamInfo().min(0).unit("N/m").describe("spring to zero").runtime()};
  Parameter<double> initial_position{this, "initial_position", 0.0, ParamInfo().unit("m").describe("position at start")};
  Parameter<int> substeps{this, "substeps", 10, ParamInfo().range(1, 1000).describe("integration steps per period")};

  double position() const { return x_; }
  double velocity() const { return v_; }

 private:
  double x_ = 0, v_ = 0;
};

}  // namespace mca::sim
