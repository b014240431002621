// sim.Gripper: the simulated parallel two-finger gripper of the paper (Fig. 3) with its
// tactile sensors: two modules of 4 x 7 cells per finger (a pad of 8 columns x 7 rows, 3.8 mm
// pitch), 12-bit values, 112 cells in all. The mock plant of the hand loop.
//
// Model (documented in README, "The simulated gripper"): the opening and the gripper's
// position along the object (pad x: lateral, pad y: downwards, mm, relative to the commanded
// grasp) follow their commands with rate limits; the fingers land with a systematic
// positioning error (error_u_mm, error_v_mm) on top.
//
// With the world (blackboard `world` from sim.StereoScene, one description of the scene for
// the cameras and the hand) the fingers are placed where the commanded 3-D grasp points (CI
// X<f> Y<f> Z<f>, the plan's points in the head frame) put them, and close on the *true*
// object: the true grasp point of finger f is the point of the true object's outline that the
// planned point's ray through the true left camera passes closest to (what the planned image
// point depicts); the closing line is horizontal through the commanded points. Each pad
// touches the object at the true grasp point, so its contact appears on the pad at the true
// point's offset from the finger centre (lateral and vertical; the component along the
// closing line only changes when the contact comes), and the object is as wide as the true
// points are apart along the closing line. Vision errors thus become contact offsets.
// Without the world (or before a plan is commanded) the object sits at the commanded grasp,
// as wide as SI width says (the old, vision-trusting model).
//
// The contact is compliant and locally convex: a pressure patch whose spread grows with the
// grip force (sigma ~ F^(1/3), Hertz-like) and whose cells sum to F / newton_per_count; each
// finger is a spring of `stiffness` N/m (the object centres itself between the fingers, so
// both see the same force). Noise is Gaussian per cell; values are clamped to 0..4095.
//
// It presents the gripper interface (gripper/gripper_interface.h), so a grasp controller drives
// it as it drives gripper.Wsg50 and a config swaps one for the other: CI opening (followed at
// the open_speed rate limit; speed, force_limit and command are accepted, the plant is in
// position mode), SO opening, speed, force, grasp state, and a link that is always up and
// fresh (connected = valid = 1, safe = 0).
#include <array>
#include <cmath>
#include <iomanip>
#include <ostream>

#include "gripper/gripper_interface.h"
#include "mca/registry.h"
#include "sim/contact_model.h"
#include "sim/world.h"
#include "tactile/patch.h"

namespace mca::sim {

class Gripper : public Module {
 public:
  static constexpr int kRows = 7, kCols = 8, kCells = kRows * kCols;
  gripper::GripperCommands cmd{this};  // CI opening (the opening command), speed, force_limit, command
  CiElement pos_u_cmd{this, "pos_u", "mm", 0, "position along the object"};
  CiElement pos_v_cmd{this, "pos_v", "mm", 0, "position downwards"};
  struct Target {  // the commanded grasp point of finger f (head frame)
    Target(Module* m, size_t f)
        : X{m, indexed("X", f), "m", 0, f == 0 ? "commanded grasp points (head frame), from the plan" : ""}, Y{m, indexed("Y", f), "m"},
          Z{m, indexed("Z", f), "m"} {}
    CiElement X, Y, Z;
  };
  std::array<Target, 2> target{{{this, 0}, {this, 1}}};
  SiElement width{this, "width", "m", 0, "object width along the grasp line (used without a world)"};
  BlackboardReader<World> world{this, "world", "the true scene (sim.StereoScene's world); without it the object is where the plan says", false};
  SoBlock cells{this, "cells", tactile::pad_cells(2, kRows, kCols)};  // finger 0 (7 x 8), then finger 1
  gripper::GripperState state{this};  // SO opening, speed, force, grasp_state, ..., valid, safe
  SoElement pos_u{this, "pos_u", "mm", 0, "measured position along the object"};
  SoElement pos_v{this, "pos_v", "mm", 0, "measured position downwards"};
  SoElement force0{this, "force0", "N", 0, "true grip force, finger 0"};
  SoElement force1{this, "force1", "N", 0, "finger 1"};
  SoElement true_error{this, "true_error", "mm", 0, "true distance of the contact from the pad centre (mean of the fingers)"};
  SoElement true_u{this, "true_u", "mm", 0, "true contact offset along the object (pad x), mean of the fingers"};
  SoElement true_v{this, "true_v", "mm", 0, "true contact offset downwards (pad y), mean of the fingers"};
  SoElement true_width{this, "true_width", "mm", 0, "the object's true width along the closing line (0: no object there)"};
  SoElement plan_error{this, "plan_error", "mm", 0, "3-D planning error: mean distance of the commanded points from the true grasp points (-1: no world or plan)"};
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

  // The ground truth of the run, for the error table of README ("One world, one plan").
  void report(std::ostream& out) const override {
    out << "\n" << path() << ": ground truth: ";
    if (plan_error_ < 0) out << "no world or no commanded grasp";
    else out << "3-D planning error " << std::fixed << std::setprecision(2) << plan_error_ << " mm";
    if (first_true_ >= 0)
      out << ", true contact error at the first contact " << first_true_ << " mm, at the end " << last_true_ << " mm";
    out << std::defaultfloat << "\n";
  }
  void start() override {
    plan_error_ = first_true_ = last_true_ = -1;
    opening_ = max_opening_mm();
    rate_ = 0;
    u_ = v_ = 0;
    rng_ = 0x9E3779B97F4A7C15ull;
  }
  void control() override {
    const double h = dt();
    auto approach = [h](double x, double target, double rate) {
      double d = target - x, m = rate * h;
      return x + std::clamp(d, -m, m);
    };
    const double before = opening_;
    opening_ = approach(opening_, std::clamp(cmd.opening(), 0.0, max_opening_mm()), open_speed());
    rate_ = h > 0 ? std::abs(opening_ - before) / h : 0.0;
    u_ = approach(u_, pos_u_cmd(), move_speed());
    v_ = approach(v_, pos_v_cmd(), move_speed());
  }
  void sense() override {
    double width_mm = width() * 1000.0;
    double cu[2], cv[2];
    for (int f = 0; f < 2; ++f) cu[f] = -(u_ + error_u_mm()), cv[f] = -(v_ + error_v_mm());  // pad coordinates
    auto w = world.read();
    double planning = -1;
    if (w && w->scene && has_target()) width_mm = true_contacts(*w->scene, cu, cv, planning);
    const bool present = object_present() && width_mm > 0;
    double pen = present ? std::max(0.0, 0.5 * (width_mm - opening_)) : 0.0;
    // a finger cannot close through the object: the plant stops where the contact force balances
    const double k_n_per_mm = stiffness() / 1000.0;  // N/m -> N/mm: pen is in mm
    const double F = k_n_per_mm * pen;
    tactile::PatchModel model{pitch_mm(), sigma_mm(), newton_per_count()};
    for (int f = 0; f < 2; ++f) {
      tactile::render_patch(patch_, kRows, kCols, cu[f], cv[f], F, model);
      for (int i = 0; i < kCells; ++i)
        cells.set(size_t(f * kCells + i), std::clamp(std::round(patch_[i] + noise_counts() * gaussian()), 0.0, 4095.0));
    }
    const double mu = 0.5 * (cu[0] + cu[1]), mv = 0.5 * (cv[0] + cv[1]);
    publish_state(F);
    pos_u.set(u_);
    pos_v.set(v_);
    force0.set(F);
    force1.set(F);
    true_error.set(F > 0 ? std::hypot(mu, mv) : -1.0);
    true_u.set(mu);
    true_v.set(mv);
    true_width.set(present ? width_mm : 0.0);
    plan_error.set(planning);
    if (planning >= 0 && plan_error_ < 0) plan_error_ = planning;
    if (F > 0) {
      if (first_true_ < 0) first_true_ = std::hypot(mu, mv);
      last_true_ = std::hypot(mu, mv);
    }
    contact.set(F > 0);
  }

 private:
  // The gripper interface's state: a plant whose link never fails.
  void publish_state(double F) {
    using G = gripper::GraspStateCode;
    state.opening.set(opening_);
    state.speed.set(rate_);
    state.force.set(F);
    state.grasp_state.set(double(int(F > 0 ? G::kHolding : rate_ > 0 ? G::kPositioning : G::kIdle)));
    state.connected.set(1);
    state.valid.set(1);
    state.state_age_ms.set(0);
    state.safe.set(0);
  }
  bool has_target() const {
    for (const auto& t : target)
      if (t.Z() <= 0) return false;  // in front of the head: a commanded point
    return true;
  }
  // The world model (sim/contact_model.h): contact offsets on both pads (mm, pad coordinates)
  // and the true width (mm) along the closing line; 0 when the closing line misses every object.
  double true_contacts(const StereoScene& scene, double* cu, double* cv, double& planning) const {
    cv::Vec3d ph[2];
    for (size_t f = 0; f < 2; ++f) ph[f] = cv::Vec3d(target[f].X(), target[f].Y(), target[f].Z());
    FingerContacts c;
    const bool hit = sim::true_contacts(scene, ph, u_ + error_u_mm(), v_ + error_v_mm(), c);
    planning = c.planning_mm;
    if (!hit) return 0;
    for (int f = 0; f < 2; ++f) cu[f] = c.cu[f], cv[f] = c.cv[f];
    return c.width_mm;
  }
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
  double plan_error_ = -1, first_true_ = -1, last_true_ = -1;
  double opening_ = 110, rate_ = 0, u_ = 0, v_ = 0;
  uint64_t rng_ = 1;
};

}  // namespace mca::sim

MCA_REGISTER_MODULE(mca::sim::Gripper, "sim.Gripper",
                    "simulated parallel gripper with 2 x 2 tactile modules of 4x7 cells (mock hand)")
