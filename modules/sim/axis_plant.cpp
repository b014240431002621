#include "sim/axis_plant.h"

#include "mca/registry.h"

namespace mca::sim {

AxisPlant::AxisPlant() {
  declare(VectorKind::kCI, {{"force", "N", 0, "applied force"}});
  declare(VectorKind::kSO, {{"position", "m", 0, "axis position"}, {"velocity", "m/s", 0, "axis velocity"}});
}

void AxisPlant::start() {
  x_ = initial_position();
  v_ = 0;
}

void AxisPlant::sense() {
  so().set(kPosition, x_);
  so().set(kVelocity, v_);
}

void AxisPlant::control() {
  // Semi-implicit Euler over the loop period, in `substeps` steps.
  const int n = substeps();
  const double h = dt() / n;
  const double f = ci()[kForce], m = mass(), c = damping(), k = stiffness();
  for (int i = 0; i < n; ++i) {
    v_ += h * (f - c * v_ - k * x_) / m;
    x_ += h * v_;
  }
}

}  // namespace mca::sim

MCA_REGISTER_MODULE(mca::sim::AxisPlant, "sim.Axis1D", "simulated 1-D axis: mass, damping, spring; force in, position out")
