// grasp.Controller (section 4.3, conclusion): a small state machine that closes the gripper,
// verifies the contacts, corrects the finger positions while the error exceeds the tolerance,
// re-measures when the match is outside the margin, holds or fails. Each state is one step
// function. Invalid tactile data (SI tactile_valid = 0, from tactile.Dsacon32's so.valid) is
// sensor loss: state sensor_lost, no correction, the current grip kept (not opened), and the
// state it left resumed when fresh data returns (a pending verification is measured again).
// An invalid gripper (SI gripper_valid = 0, from a gripper module's so.valid: stale state, a
// fault, its safe state) is treated the same: no new motion is commanded on stale state.
// The controller drives any gripper of the gripper interface (gripper/gripper_interface.h):
// it streams the target opening (CI opening, follow mode) and reads the measured opening.
// Lateral corrections need something that moves the fingers along the object (sim.Gripper's
// pos_u, pos_v; on a robot, the arm): without it (can_position false) an error beyond the
// tolerance fails the grasp instead of waiting for a move that never comes.
#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <vector>

#include "mca/registry.h"

namespace mca::grasp {

class Controller : public Module {
 public:
  enum class State { kWaitPlan = 0, kApproach, kContact, kVerify, kCorrect, kHold, kFail, kSensorLost };
  static const char* name_of(State s) {
    static const char* n[] = {"wait-plan", "approach", "contact", "verify", "correct", "hold", "fail", "sensor_lost"};
    return n[int(s)];
  }
  struct PointIn {  // grasp point of finger f of the latched plan (head frame)
    PointIn(Module* m, size_t f) : X{m, indexed("X", f), "m"}, Y{m, indexed("Y", f), "m"}, Z{m, indexed("Z", f), "m"} {}
    SiElement X, Y, Z;
  };
  struct PointCmd {  // where finger f is sent: the latched plan's point (head frame)
    PointCmd(Module* m, size_t f)
        : X{m, indexed("X", f), "m", 0, f == 0 ? "commanded grasp points (HCS), the latched plan's; 0 while waiting" : ""},
          Y{m, indexed("Y", f), "m"}, Z{m, indexed("Z", f), "m"} {}
    CoElement X, Y, Z;
  };
  SiElement plan_ok{this, "plan_ok", "", 0, "accepted stereo grasp points"};
  SiElement width{this, "width", "m", 0, "object width along the grasp line (vision)"};
  SiElement plan_frame{this, "plan_frame", "", 0, "vision frame of the plan (0: none)"};
  std::array<PointIn, 2> plan_points{{{this, 0}, {this, 1}}};
  SiBlock force{this, "force", 2, "N"};      // force0, force1
  SiBlock contact{this, "contact", 2};       // contact0, contact1
  SiElement opening{this, "opening", "mm", 0, "measured opening"};
  SiElement pos_u{this, "pos_u", "mm", 0, "measured lateral position"};
  SiElement pos_v{this, "pos_v", "mm", 0, "measured vertical position"};
  SiElement match_valid{this, "match_valid"};
  SiElement match_seq{this, "match_seq"};
  SiElement cu{this, "cu", "mm", 0, "contact offset along the object"};
  SiElement cv{this, "cv", "mm", 0, "contact offset downwards"};
  SiElement error{this, "error", "mm", 0, "measured grasp error"};
  SiBlock at_border{this, "at_border", 2};   // at_border0, at_border1
  SiBlock hausdorff{this, "hausdorff", 2, "px"};  // hausdorff0, hausdorff1
  SiElement plan_alive{this, "plan_alive", "", 1, "0: the plan is stale or its publisher lost (a remote plan's <name>_alive): no grasp starts on it; default 1"};
  SiElement tactile_valid{this, "tactile_valid", "", 1, "0: tactile data stale or link down (sensor loss); default 1 (no edge: always valid)"};
  SiElement gripper_valid{this, "gripper_valid", "", 1, "0: the gripper's state is stale or it is in its safe state (treated as sensor loss); default 1"};
  CoElement opening_cmd{this, "opening", "mm", 110, "opening command"};
  CoElement pos_u_cmd{this, "pos_u", "mm", 0, "lateral position command"};
  CoElement pos_v_cmd{this, "pos_v", "mm", 0, "vertical position command"};
  CoElement measure_cmd{this, "measure", "", 0, "measurement request counter"};
  CoElement hold_cmd{this, "hold", "", 0, "1 while a grasp is under way (the plan stays latched)"};
  std::array<PointCmd, 2> target_cmd{{{this, 0}, {this, 1}}};
  SoElement state_out{this, "state", "", 0, "0 wait-plan 1 approach 2 contact 3 verify 4 correct 5 hold 6 fail 7 sensor_lost"};
  SoElement grasp_error{this, "grasp_error", "mm", 0, "last measured grasp error"};
  SoElement corrections{this, "corrections"};
  SoElement remeasures{this, "remeasures"};
  SoElement state_time{this, "state_time", "s", 0, "time in the current state"};
  SoElement sensor_losses{this, "sensor_losses", "", 0, "times the tactile data or the gripper's state became invalid"};
  SoElement grasp_frame{this, "grasp_frame", "", 0, "vision frame of the plan the grasp runs on"};
  SoElement plan_good_s{this, "plan_good_s", "s", 0, "while waiting: how long the plan has been good (accepted, alive); 0: no good plan"};

  Parameter<double> target_force{this, "target_force", 3.0, ParamInfo().min(0).unit("N").describe("grip force to hold").runtime()};
  Parameter<double> contact_force{this, "contact_force", 0.3, ParamInfo().min(0).unit("N").describe("force that counts as contact").runtime()};
  Parameter<double> tolerance_mm{this, "tolerance_mm", 1.0, ParamInfo().min(0).unit("mm").describe("grasp error to accept").runtime()};
  Parameter<double> margin_px{this, "margin_px", 6.0, ParamInfo().min(0).unit("px").describe("a match worse than this is re-measured").runtime()};
  Parameter<double> max_step_mm{this, "max_step_mm", 4.0, ParamInfo().min(0.1).unit("mm").describe("largest correction per step").runtime()};
  Parameter<double> clearance_mm{this, "clearance_mm", 10.0, ParamInfo().min(0).unit("mm").describe("pre-grasp opening beyond the object").runtime()};
  Parameter<double> release_mm{this, "release_mm", 1.5, ParamInfo().min(0).unit("mm").describe("opening while correcting").runtime()};
  Parameter<double> close_speed{this, "close_speed", 40.0, ParamInfo().min(0.1).unit("mm/s").describe("approach speed").runtime()};
  Parameter<double> force_gain{this, "force_gain", 10.0, ParamInfo().min(0).unit("mm/(N s)").describe("opening change per force error").runtime()};
  Parameter<double> settle_s{this, "settle_s", 0.05, ParamInfo().min(0).unit("s").describe("contact settling before measuring").runtime()};
  Parameter<double> max_overtravel_mm{this, "max_overtravel_mm", 8.0, ParamInfo().min(0).unit("mm").describe("closing this far past the object without contact fails").runtime()};
  Parameter<int> max_remeasures{this, "max_remeasures", 5, ParamInfo().min(0).describe("failed measurements before 'fail'").runtime()};
  Parameter<double> max_opening_mm{this, "max_opening_mm", 110.0, ParamInfo().min(1).unit("mm")};
  Parameter<bool> can_position{this, "can_position", true,
                                ParamInfo().describe("the fingers can be moved along the object (CO pos_u, pos_v are executed); false: an error beyond the tolerance fails").runtime()};
  Parameter<double> plan_settle_s{this, "plan_settle_s", 0.0,
                                  ParamInfo().min(0).unit("s").describe("a plan must stay good (accepted, alive) this long before a grasp starts").runtime()};

  void configure() override { trace_.reserve(kTraceMax); }
  void start() override {
    state_ = State::kWaitPlan;
    opening_ = max_opening_mm();
    pos_u_ = pos_v_ = 0;
    measure_ = 0;
    corrections_ = remeasures_ = 0;
    since_ = now();
    trace_.clear();
    error_ = -1;
    started_ = false;
    sensor_losses_ = 0;
    resume_ = State::kWaitPlan;
    plan_good_ = false;
  }
  void sense() override {
    state_out.set(double(int(state_)));
    state_time.set(to_seconds(now() - since_));
  }
  void control() override {
    if (!started_) {
      started_ = true;
      t0_ = now();
      since_ = now();
    }
    const Cycle in = read_cycle();
    // Sensor loss: the tactile inputs (or the gripper's state) mean nothing now. Keep the grip
    // as it is (no regulation, no correction, no opening) until fresh data returns, then resume.
    if (!in.tactile_ok && state_ != State::kSensorLost && state_ != State::kFail) {
      resume_ = state_ == State::kVerify ? State::kContact : state_;  // a pending measurement: again
      ++sensor_losses_;
      go(State::kSensorLost);
    }
    step(in);
    opening_ = std::clamp(opening_, 0.0, max_opening_mm());
    write_commands();
  }
  void report(std::ostream& out) const override {
    out << "\n" << path() << ": grasp controller ended in '" << name_of(state_) << "' after " << corrections_
        << " correction(s) and " << remeasures_ << " re-measurement(s)\n  grasp error over time:\n";
    out << "     time (s)   error (mm)   contact offset u, v (mm)\n";
    for (const auto& t : trace_)
      out << std::fixed << std::setprecision(3) << "  " << std::setw(10) << t.time << "  " << std::setw(10) << t.error
          << "    " << std::setw(7) << t.cu << ", " << std::setw(7) << t.cv << "\n";
    out << std::defaultfloat;
  }
  State state() const { return state_; }

 private:
  // What every state looks at in one cycle.
  struct Cycle {
    double h;         // the cycle time (s)
    double grip;      // mean force of the two pads (N)
    double width_mm;  // the object's width from the plan
    bool both;        // both pads in contact with at least contact_force
    bool tactile_ok;  // the tactile data and the gripper's state are fresh
  };
  Cycle read_cycle() const {
    Cycle in;
    in.h = dt();
    in.grip = 0.5 * (force[0] + force[1]);
    in.both = contact[0] > 0 && contact[1] > 0 && force[0] >= contact_force() && force[1] >= contact_force();
    in.width_mm = width() * 1000.0;
    in.tactile_ok = tactile_valid() >= 1 && gripper_valid() >= 1;
    return in;
  }
  // One cycle of the current state: each state has its own step, which may go() to the next.
  void step(const Cycle& in) {
    switch (state_) {
      case State::kWaitPlan: return step_wait_plan(in);
      case State::kApproach: return step_approach(in);
      case State::kContact: return step_contact(in);
      case State::kVerify: return step_verify(in);
      case State::kCorrect: return step_correct();
      case State::kHold: return step_hold(in);
      case State::kFail: return step_fail();
      case State::kSensorLost: return step_sensor_lost(in);
    }
  }
  // Open; start the approach once the plan has been good (accepted, alive) for plan_settle_s.
  void step_wait_plan(const Cycle& in) {
    opening_ = max_opening_mm();
    if (!(plan_ok() >= 2 && in.width_mm > 1 && plan_alive() >= 1)) {  // a stale plan is no plan
      plan_good_ = false;
      return;
    }
    if (!plan_good_) plan_good_ = true, good_since_ = now();
    if (to_seconds(now() - good_since_) >= plan_settle_s()) {
      opening_ = std::min(max_opening_mm(), in.width_mm + clearance_mm());
      plan_good_ = false;
      go(State::kApproach);
    }
  }
  // Close at close_speed until both pads touch; closing too far past the object fails.
  void step_approach(const Cycle& in) {
    opening_ -= close_speed() * in.h;
    if (in.both) go(State::kContact);
    else if (opening_ < in.width_mm - max_overtravel_mm() || opening_ <= 0) go(State::kFail);
  }
  // Regulate the force; once it is near the target and settled, request a measurement.
  void step_contact(const Cycle& in) {
    regulate(in);
    if (!in.both && to_seconds(now() - since_) > 0.5) {
      go(State::kFail);
    } else if (std::abs(in.grip - target_force()) < 0.2 * target_force() && to_seconds(now() - since_) >= settle_s()) {
      measure_ += 1;
      go(State::kVerify);
    }
  }
  // Wait for the matcher's answer; hold, measure again, or correct by the measured offset.
  void step_verify(const Cycle& in) {
    regulate(in);
    if (match_seq() != measure_) return;  // waiting for the answer
    if (match_valid() < 1) return measure_again();
    error_ = error();
    record();
    if (error_ <= tolerance_mm()) go(State::kHold);
    else if (!can_position()) go(State::kFail);  // nothing can move the fingers onto the contact
    else if (hausdorff[0] > margin_px() || hausdorff[1] > margin_px()) measure_again();  // outside the margin
    else start_correction();
  }
  // Move the pads onto the contacts (bounded step), released a little.
  void start_correction() {
    double du = cu(), dv = cv(), n = std::hypot(du, dv);
    double k = n > max_step_mm() ? max_step_mm() / n : 1.0;
    target_u_ = pos_u_ + k * du;
    target_v_ = pos_v_ + k * dv;
    opening_ += release_mm();
    ++corrections_;
    go(State::kCorrect);
  }
  void measure_again() {
    if (++remeasures_ > max_remeasures()) go(State::kFail);
    else go(State::kContact);
  }
  // Command the corrected position; approach again once the fingers are there.
  void step_correct() {
    pos_u_ = target_u_;
    pos_v_ = target_v_;
    if (std::abs(pos_u() - target_u_) < 0.05 && std::abs(pos_v() - target_v_) < 0.05) go(State::kApproach);
  }
  void step_hold(const Cycle& in) {
    regulate(in);
    if (!in.both) go(State::kFail);
  }
  void step_fail() { opening_ = max_opening_mm(); }
  void step_sensor_lost(const Cycle& in) {
    if (in.tactile_ok) go(resume_);  // opening_, pos_u_, pos_v_ and measure_ stay as they were
  }
  void regulate(const Cycle& in) { opening_ -= force_gain() * (target_force() - in.grip) * in.h; }
  void write_commands() {
    opening_cmd.set(opening_);
    pos_u_cmd.set(pos_u_);
    pos_v_cmd.set(pos_v_);
    measure_cmd.set(measure_);
    // from the cycle a grasp starts, the matcher keeps the plan latched (CO hold): its points
    // on SI are the grasp's plan, sent to the fingers as they are
    const bool waiting = state_ == State::kWaitPlan;
    hold_cmd.set(waiting ? 0.0 : 1.0);
    for (size_t f = 0; f < 2; ++f) {
      target_cmd[f].X.set(waiting ? 0.0 : plan_points[f].X());
      target_cmd[f].Y.set(waiting ? 0.0 : plan_points[f].Y());
      target_cmd[f].Z.set(waiting ? 0.0 : plan_points[f].Z());
    }
    grasp_frame.set(waiting ? 0.0 : plan_frame());
    plan_good_s.set(waiting && plan_good_ ? std::max(1e-9, to_seconds(now() - good_since_)) : 0.0);
    grasp_error.set(error_);
    corrections.set(corrections_);
    remeasures.set(remeasures_);
    sensor_losses.set(sensor_losses_);
  }
  void go(State s) {
    state_ = s;
    since_ = now();
  }
  void record() {
    if (trace_.size() < kTraceMax) trace_.push_back({to_seconds(now() - t0_), error_, cu(), cv()});
  }
  struct TracePoint {
    double time, error, cu, cv;
  };
  static constexpr size_t kTraceMax = 256;
  State state_ = State::kWaitPlan;
  double opening_ = 0, pos_u_ = 0, pos_v_ = 0, target_u_ = 0, target_v_ = 0, measure_ = 0, error_ = -1;
  int corrections_ = 0, remeasures_ = 0, sensor_losses_ = 0;
  State resume_ = State::kWaitPlan;  // where sensor_lost goes back to
  TimePoint since_{0}, t0_{0}, good_since_{0};
  bool started_ = false, plan_good_ = false;
  std::vector<TracePoint> trace_;
};

}  // namespace mca::grasp

MCA_REGISTER_MODULE(mca::grasp::Controller, "grasp.Controller",
                    "grasp state machine: approach, contact, verify, correct, hold, fail, sensor_lost")
