// sim.Gripper: the simulated parallel two-finger gripper of the paper (Fig. 3) with its
// tactile sensors: two modules of 4 x 7 cells per finger (a pad of 8 columns x 7 rows, 3.8 mm
// pitch), 12-bit values, 112 cells in all. The mock plant of the hand loop.
//
// Model (documented in README, "The simulated gripper"): the opening and the gripper's
// position along the object (pad x: lateral, pad y: downwards, mm, relative to the planned
// grasp) follow their commands with rate limits; the fingers land with a systematic
// positioning error (error_u_mm, error_v_mm) on top. The object, as wide as the vision
// measured it (SI width), touches each pad in a compliant, locally convex contact at the
// planned grasp point: so the contact appears on the pad at -(position + error), as a
// pressure patch whose spread grows with the grip force (sigma ~ F^(1/3), Hertz-like) and
// whose cells sum to F / newton_per_count; each finger is a spring of `stiffness` N/m.
// Noise is Gaussian per cell; values are clamped to 0..4095.
#include <cmath>

#include "mca/registry.h"
#include "tactile/patch.h"

namespace mca::sim {

class Gripper : public Module {
 public:
  static constexpr int kRows = 7, kCols = 8, kCells = kRows * kCols;
  CiElement opening_cmd{this, "opening", "mm", 110, "opening command"};
  CiElement pos_u_cmd{this, "pos_u", "mm", 0, "position along the object"};
  CiElement pos_v_cmd{this, "pos_v", "mm", 0, "position downwards"};
  SiElement width{this, "width", "m", 0, "object width along the grasp line"};
  SoBlock cells{this, "cells", tactile::pad_cells(2, kRows, kCols)};  // finger 0 (7 x 8), then finger 1
  SoElement opening{this, "opening", "mm", 0, "measured opening"};
  SoElement pos_u{this, "pos_u", "mm", 0, "measured position along the object"};
  SoElement pos_v{this, "pos_v", "mm", 0, "measured position downwards"};
  SoElement force0{this, "force0", "N", 0, "true grip force, finger 0"};
  SoElement force1{this, "force1", "N", 0, "finger 1"};
  SoElement true_error{this, "true_error", "mm", 0, "true distance of the contact from the pad centre"};
  SoElement contact{this, "contact", "", 0, "1 while the fingers touch the object"};

  Parameter<double> error_u_mm{this, "error_u_mm", 6.0, ParamInfo().unit("mm").describe("systematic finger positioning error along the object").runtime()};
  Parameter<double> error_v_mm{this, "error_v_mm", 0.0, ParamInfo().unit("mm").describe("systematic error downwards").runtime()};
  Parameter<double> open_speed{this, "open_speed", 60.0, ParamInfo().min(0.1).unit("mm/s").describe("opening rate limit").runtime()};
  Parameter<double> move_speed{this, "move_speed", 40.0, ParamInfo().min(0.1).unit("mm/s").describe("position rate limit").runtime()};
  Parameter<double> stiffness{this, "stiffness", 1500, ParamInfo().min(10).unit("N/m").describe("contact stiffness per finger").runtime()};
  Parameter<double> newton_per_count{this, "newton_per_count", 0.001, ParamInfo().min(1e-9).unit("N/count").describe("sensor calibration").runtime()};
  Parameter<double> sigma_mm{this, "sigma_mm", 2.5, ParamInfo().min(0.1).unit("mm").describe("patch spread at 3 N").runtime()};
  Parameter<double> noise_counts{this, "noise_counts", 8.0, ParamInfo().min(0).unit("counts").describe("cell noise (sigma)").runtime()};
  Parameter<bool> object_present{this, "object_present", true, ParamInfo().describe("false: the object was removed").runtime()};
  Parameter<double> max_opening_mm{this, "max_opening_mm", 110.0, ParamInfo().min(1).unit("mm")};
  Parameter<double> pitch_mm{this, "pitch_mm", 3.8, ParamInfo().min(0.01).unit("mm")};

  void start() override {
    opening_ = max_opening_mm();
    u_ = v_ = 0;
    rng_ = 0x9E3779B97F4A7C15ull;
  }
  void control() override {
    const double h = dt();
    auto approach = [h](double x, double target, double rate) {
      double d = target - x, m = rate * h;
      return x + std::clamp(d, -m, m);
    };
    opening_ = approach(opening_, std::clamp(opening_cmd(), 0.0, max_opening_mm()), open_speed());
    u_ = approach(u_, pos_u_cmd(), move_speed());
    v_ = approach(v_, pos_v_cmd(), move_speed());
  }
  void sense() override {
    const double width_mm = width() * 1000.0;
    const bool present = object_present() && width_mm > 0;
    double pen = present ? std::max(0.0, 0.5 * (width_mm - opening_)) : 0.0;
    // a finger cannot close through the object: the plant stops where the contact force balances
    const double k_n_per_mm = stiffness() / 1000.0;  // N/m -> N/mm: pen is in mm
    const double F = k_n_per_mm * pen;
    const double cu = -(u_ + error_u_mm()), cv = -(v_ + error_v_mm());  // contact in pad coordinates
    tactile::PatchModel model{pitch_mm(), sigma_mm(), newton_per_count()};
    tactile::render_patch(patch_, kRows, kCols, cu, cv, F, model);  // both pads: same contact model
    for (int f = 0; f < 2; ++f)
      for (int i = 0; i < kCells; ++i)
        cells.set(size_t(f * kCells + i), std::clamp(std::round(patch_[i] + noise_counts() * gaussian()), 0.0, 4095.0));
    opening.set(opening_);
    pos_u.set(u_);
    pos_v.set(v_);
    force0.set(F);
    force1.set(F);
    true_error.set(F > 0 ? std::hypot(cu, cv) : -1.0);
    contact.set(F > 0);
  }

 private:
  double gaussian() {  // Box-Muller on a xorshift generator: deterministic, no allocation
    auto next = [this] {
      rng_ ^= rng_ << 13;
      rng_ ^= rng_ >> 7;
      rng_ ^= rng_ << 17;
      return (double(rng_ >> 11) + 0.5) / 9007199254740992.0;
    };
    double a = next(), b = next();
    return std::sqrt(-2 * std::log(a)) * std::cos(2 * M_PI * b);
  }
  double patch_[kCells] = {};
  double opening_ = 110, u_ = 0, v_ = 0;
  uint64_t rng_ = 1;
};

}  // namespace mca::sim

MCA_REGISTER_MODULE(mca::sim::Gripper, "sim.Gripper",
                    "simulated parallel gripper with 2 x 2 tactile modules of 4x7 cells (mock hand)")
