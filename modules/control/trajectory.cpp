#include "control/trajectory.h"

#include <algorithm>
#include <cmath>

#include "mca/registry.h"

namespace mca::control {

void Trajectory::start() {
  pos_ = initial_position();
  vel_ = 0;
}

void Trajectory::control() {
  const double h = dt();
  const double a = max_acceleration(), vmax = max_velocity();
  const double d = target() - pos_;
  // Velocity that still allows stopping at the target: v^2 = 2 a |d| (braking distance),
  // taken half a step ahead so the discrete profile does not overshoot.
  double stop_v = std::sqrt(std::max(0.0, 2.0 * a * std::fabs(d) + 0.25 * a * a * h * h)) - 0.5 * a * h;
  double v_des = std::copysign(std::min(vmax, std::max(0.0, stop_v)), d);
  double dv = std::clamp(v_des - vel_, -a * h, a * h);
  double v_new = vel_ + dv;
  double p_new = pos_ + 0.5 * (vel_ + v_new) * h;
  if (std::fabs(d) <= std::fabs(v_new) * h && std::fabs(v_new) <= a * h) {  // arrive
    p_new = target();
    v_new = 0;
  }
  double acc = h > 0 ? (v_new - vel_) / h : 0.0;
  pos_ = p_new;
  vel_ = v_new;
  position.set(pos_);
  velocity.set(vel_);
  acceleration.set(acc);
}

}  // namespace mca::control

MCA_REGISTER_MODULE(mca::control::Trajectory, "control.Trajectory", "trapezoidal setpoint profile bounded in velocity and acceleration")
