#include "control/pid.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>

#include "mca/registry.h"

namespace mca::control {

void Pid::start() {
  integral_ = 0;
  sum_sq_ = max_abs_ = 0;
  samples_ = 0;
}

void Pid::control() {
  const double e = setpoint() - measured();
  const double de = setpoint_rate() - measured_rate();
  const double lim = output_limit();
  double u_p = kp() * e + kd() * de;
  double next_integral = integral_ + e * dt();
  double u = u_p + ki() * next_integral;
  // Anti-windup: integrate only while the output is not saturated in the error's direction.
  if (std::fabs(u) <= lim || (u > 0) != (e > 0)) integral_ = next_integral;
  u = std::clamp(u_p + ki() * integral_, -lim, lim);
  output.set(u);
  error.set(e);
  sum_sq_ += e * e;
  max_abs_ = std::max(max_abs_, std::fabs(e));
  ++samples_;
}

void Pid::report(std::ostream& out) const {
  if (!samples_) return;
  out << path() << ": tracking error RMS " << std::setprecision(4) << std::sqrt(sum_sq_ / double(samples_))
      << ", max " << max_abs_ << " over " << samples_ << " cycles\n";
}

}  // namespace mca::control

MCA_REGISTER_MODULE(mca::control::Pid, "control.Pid", "PID controller with velocity feed-forward, output limit and anti-windup")
