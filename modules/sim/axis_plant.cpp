#include "sim/axis_plant.h"

#include "mca/registry.h"

namespace mca::sim {

void AxisPlant::start() {
  x_ = initial_position();
  v_ = 0;
}

void AxisPlant::sense() {
  position_out.set(x_);
  velocity_out.set(v_);
}

void AxisPlant::control() {
  // Semi-implicit Euler over the loop period, in `substeps` steps.
  const int n = substeps();
  const double h = dt() / n;
  const double f = force(), m = mass(), c = damping(), k = stiffness();
  for (int i = 0; i < n; ++i) {
    v_ += h * (f - c * v_ - k * x_) / m;
    x_ += h * v_;
  }
}

}  // namespace mca::sim

MCA_REGISTER_MODULE(mca::sim::AxisPlant, "sim.Axis1D", "simulated 1-D axis: mass, damping, spring; force in, position out")
