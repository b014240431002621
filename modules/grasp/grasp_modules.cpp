// The grasp layer as modules:
//  - grasp.TactileVisualMatcher (section 4.2): on request, back-projects each pad's contact
//    cells S through TtoH (eqs. 9-10, from the frames) into the left image and matches them
//    with the visual grasp region V around the planned grasp point by the Hausdorff distance
//    (eq. 14), searching the offset over a 7 x 7 window; the offset is the grasp error.
//  - grasp.Controller (section 4.3, conclusion): a small state machine that closes the
//    gripper, verifies the contacts, corrects the finger positions while the error exceeds
//    the tolerance, re-measures when the match is outside the margin, holds or fails. Invalid
//    tactile data (SI tactile_valid = 0, from tactile.Dsacon32's so.valid) is sensor loss:
//    state sensor_lost, no correction, the current grip kept (not opened), and the state it
//    left resumed when fresh data returns (a pending verification is measured again).
#include <array>
#include <iomanip>
#include <ostream>

#include "grasp/frame_board.h"
#include "grasp/frames.h"
#include "grasp/hausdorff.h"
#include "grasp/similarity.h"
#include "mca/config.h"
#include "mca/registry.h"
#include "tactile/patch.h"
#include "sim/world.h"
#include "vision/grasp_plan.h"
#include "vision/stereo_rig.h"

namespace mca::grasp {

constexpr int kPadRows = 7, kPadCols = 8, kPadCells = kPadRows * kPadCols;

// ---- grasp.TactileVisualMatcher ------------------------------------------------------------

class TactileVisualMatcher : public Module {
 public:
  // SI: 112 cells (finger 0 then 1, row-major), the controller's measurement request and hold.
  SiBlock cells{this, "cells", tactile::pad_cells(2, kPadRows, kPadCols)};
  SiElement measure{this, "measure", "", 0, "measurement request counter"};
  SiElement hold{this, "hold", "", 0, "1 while a grasp is under way: keep the latched plan"};
  // The plan from the vision loop: one plan record (vision.PlanRecord), read whole.
  BlackboardReader<vision::GraspPlan> plan{this, "plan", "the plan record of the vision loop (grasp points, region contours V)"};
  BlackboardReader<sim::World> world{this, "world", "simulation: the head pose over the table (else the frames file's wcs_hcs)", false};
  BlackboardWriter<FrameSet> frame_set{this, "frame_set", "the frames WCS->HCS->GCS->TCS, every 10th cycle and on a change (for live views and recordings)", false};

  struct PlanOut {  // the latched plan's grasp point of finger f, head frame
    PlanOut(Module* m, size_t f)
        : X{m, indexed("X", f), "m", 0, f == 0 ? "latched plan: 3-D grasp points (HCS)" : ""}, Y{m, indexed("Y", f), "m"}, Z{m, indexed("Z", f), "m"} {}
    SoElement X, Y, Z;
  };
  struct FingerOut {  // the match of finger f
    FingerOut(Module* m, size_t f)
        : cu{m, indexed("cu", f), "mm"}, cv{m, indexed("cv", f), "mm"}, error{m, indexed("error", f), "mm"},
          hausdorff{m, indexed("hausdorff", f), "px"}, at_border{m, indexed("at_border", f)}, contact{m, indexed("contact", f)} {}
    SoElement cu, cv, error, hausdorff, at_border, contact;
  };
  SoElement valid{this, "valid", "", 0, "1 when both pads matched"};
  SoElement seq{this, "seq", "", 0, "measurements done (answers 'measure')"};
  SoElement cu{this, "cu", "mm", 0, "mean contact offset along the object (pad x)"};
  SoElement cv{this, "cv", "mm", 0, "mean contact offset downwards (pad y)"};
  SoElement error{this, "error", "mm", 0, "grasp error: |mean contact offset|"};
  std::array<FingerOut, 2> fingers{{{this, 0}, {this, 1}}};
  SoElement plan_ok{this, "plan_ok", "", 0, "latched plan: grasp points accepted in both images"};
  SoElement plan_frame{this, "plan_frame", "", 0, "latched plan: its vision frame (0: none yet)"};
  SoElement plan_width{this, "plan_width", "m", 0, "latched plan: |X0 - X1|"};
  std::array<PlanOut, 2> plan_points{{{this, 0}, {this, 1}}};

  Parameter<std::string> frames{this, "frames", "", ParamInfo().file().describe("frames file: GCS->TCS of the pads, and WCS->HCS unless a world gives it; required")};
  Parameter<int> window{this, "window", 7, ParamInfo().range(3, 31).unit("px").describe("search window (odd)").runtime()};
  Parameter<double> threshold_counts{this, "threshold_counts", 50, ParamInfo().range(0, 4095).unit("counts").describe("contact threshold: a cell above it is in contact").runtime()};
  Parameter<double> pitch_mm{this, "pitch_mm", 3.8, ParamInfo().min(0.01).unit("mm").runtime()};
  EnumParameter<HausdorffMetric> metric{this, "metric", HausdorffMetric::kMean, {{"mean", HausdorffMetric::kMean}, {"max", HausdorffMetric::kMax}},
                                        ParamInfo().describe("max: eq. 14 as written; mean: its max replaced by the mean (modified Hausdorff), "
                                                             "which localises a contact area along a contour line").runtime()};

  void configure() override {
    if (frames().empty()) throw ConfigError("parameter 'frames' is required (the frames file)");
    frames_ = Frames::load(frames.resolve_path(frames()));
    if (world.connected() && frames_.has_head)
      throw ConfigError(frames_.head_where, "wcs_hcs restates the head pose, which the world (blackboard '" + world.board()->name() +
                                                "', the scene file) already gives; remove it from the frames file");
    if (!world.connected() && !frames_.has_head)
      throw ConfigError(SourceLocation{frames.resolve_path(frames()), 0, 0}, "frames file needs 'wcs_hcs' (the head pose), as no world is connected");
  }
  void start() override {
    latched_ = vision::GraspPlan{};
    last_request_ = 0;
    head_known_ = frames_.has_head;
    frames_frame_ = ~uint64_t(0);
  }
  void sense() override {
    if (!head_known_) {  // the world's head pose, once it is published
      if (auto w = world.read(); w && w->scene) {
        const cv::Matx33d R = w->scene->table_to_head_rotation();  // x_head = R x_table + t
        const cv::Vec3d t = w->scene->table_to_head_translation();
        Eigen::Matrix3d Rh;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) Rh(r, c) = R(c, r);  // the head's axes in the table frame: R^T
        frames_.wcs_hcs.linear() = Rh;
        frames_.wcs_hcs.translation() = -Rh * Eigen::Vector3d(t[0], t[1], t[2]);
        head_known_ = true;
      }
    }
    // Latch: while no grasp is under way, follow the newest plan record; during a grasp keep
    // the one it started on. Copying the fixed-size record does not allocate.
    if (hold() < 1) {
      if (auto p = plan.read(); p && p->frame != latched_.frame) latched_ = *p;
    }
    publish_plan();
    publish_frames();
    const double request = measure();
    if (request == last_request_) return;
    last_request_ = request;
    bool ok = latched_.ok() && head_known_;
    double su = 0, sv = 0;
    Eigen::Isometry3d gcs[2];
    if (!gripper_frames(gcs)) ok = false;
    for (int f = 0; f < 2 && ok; ++f) {
      const vision::GraspPlan::Finger& pf = latched_.finger[f];
      const Eigen::Isometry3d& hcs_gcs = gcs[f];
      // TtoH, eq. 10, with the left camera matrix the plan's 3-D points were computed with
      const Similarity2 tth = tactile_to_image(frames_.hcs_tcs(hcs_gcs, f), latched_.K);
      // S: the contact cells back-projected into the left image
      size_t ns = 0;
      cv::Point2d mean;
      for (int r = 0; r < kPadRows; ++r)
        for (int c = 0; c < kPadCols; ++c) {
          if (!(cells[size_t(f * kPadCells + r * kPadCols + c)] > threshold_counts())) continue;
          cv::Point2d pad((c - (kPadCols - 1) / 2.0) * pitch_mm(), (r - (kPadRows - 1) / 2.0) * pitch_mm());
          S_[ns] = tth.apply(pad);
          mean += S_[ns++];
        }
      FingerOut& out = fingers[size_t(f)];
      out.contact.set(ns > 0);
      if (!ns) {
        ok = false;
        break;
      }
      mean *= 1.0 / double(ns);
      // V: the grasp region's contour points (section 4.3) around the planned point g, as far
      // along the contour as S extends along it (at least half a cell): the segment of the
      // real contour that the contact should cover when the finger sits on g. The contour
      // runs in its own direction in the image (perpendicular to the region's normal), not
      // along the pad's axes.
      const cv::Point2d g = pf.left;
      const double nn = std::hypot(pf.normal.x, pf.normal.y);
      const cv::Point2d along = nn > 0 ? cv::Point2d(-pf.normal.y / nn, pf.normal.x / nn) : tth.apply_vector({1, 0}) * (1.0 / tth.s);
      double extent = 0;
      for (size_t i = 0; i < ns; ++i) extent = std::max(extent, std::abs((S_[i] - mean).dot(along)));
      extent = std::max(extent, 0.5 * pitch_mm() * tth.s);
      size_t nv = 0;
      for (int i = 0; i < pf.region_points; ++i)
        if (std::abs((pf.region[i] - g).dot(along)) <= extent) V_[nv++] = pf.region[i];
      if (nv == 0) {  // a plan without region points: nothing to match against
        ok = false;
        break;
      }
      OffsetMatch m = search_offset(S_, ns, V_, nv, window() / 2, 1.0, metric());
      // S + offset = V: the contact sits at -offset from the planned point, in pad mm
      const Similarity2 inv = tth.inverse();
      const cv::Point2d c = inv.apply_vector(-m.offset);
      out.cu.set(c.x);
      out.cv.set(c.y);
      out.error.set(std::hypot(c.x, c.y));
      out.hausdorff.set(m.distance);
      out.at_border.set(m.at_border);
      su += c.x;
      sv += c.y;
    }
    valid.set(ok);
    if (ok) {
      cu.set(su / 2);
      cv.set(sv / 2);
      error.set(std::hypot(su / 2, sv / 2));
    }
    seq.set(request);
  }

 private:
  // The gripper frame of each finger from the latched plan: x the closing line (horizontal),
  // z the table normal, the origin at the finger's planned contact. False when the plan's
  // points do not give a closing line.
  bool gripper_frames(Eigen::Isometry3d (&gcs)[2]) const {
    Eigen::Vector3d P[2];
    for (size_t f = 0; f < 2; ++f) P[f] = Eigen::Vector3d(latched_.finger[f].X.x, latched_.finger[f].X.y, latched_.finger[f].X.z);
    const Eigen::Vector3d z = frames_.table_normal_in_head();
    Eigen::Vector3d x = P[1] - P[0];
    x -= x.dot(z) * z;
    if (x.norm() < 1e-6) return false;
    x.normalize();
    const Eigen::Vector3d y = z.cross(x);
    for (int f = 0; f < 2; ++f) {
      gcs[f] = Eigen::Isometry3d::Identity();
      gcs[f].linear().col(0) = x;
      gcs[f].linear().col(1) = y;
      gcs[f].linear().col(2) = z;
      gcs[f].translation() = P[f];
    }
    return true;
  }
  static void to_pose(const Eigen::Isometry3d& T, FramePose& out) {
    const Eigen::Quaterniond q(T.linear());
    for (int i = 0; i < 3; ++i) out.t[i] = T.translation()[i];
    out.q[0] = q.x(), out.q[1] = q.y(), out.q[2] = q.z(), out.q[3] = q.w();
  }
  // Every 10th cycle (the frames hardly move), and when the head or the latched plan changed.
  void publish_frames() {
    if (!frame_set.connected()) return;
    const bool changed = latched_.frame != frames_frame_ || head_known_ != frames_head_;
    if (!changed && cycle() % 10 != 0) return;
    frames_frame_ = latched_.frame;
    frames_head_ = head_known_;
    FrameSet& s = frame_set.begin_write();
    s.head_known = head_known_;
    to_pose(frames_.wcs_hcs, s.wcs_hcs);
    Eigen::Isometry3d gcs[2] = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
    s.gripper_known = latched_.frame != 0 && head_known_ && gripper_frames(gcs);
    for (int f = 0; f < 2; ++f) {
      to_pose(s.gripper_known ? gcs[f] : Eigen::Isometry3d::Identity(), s.hcs_gcs[f]);
      to_pose(frames_.gcs_tcs[f], s.gcs_tcs[f]);
    }
    frame_set.commit();
  }
  void publish_plan() {
    plan_ok.set(latched_.frame && head_known_ ? double(latched_.accepted) : 0.0);
    plan_frame.set(double(latched_.frame));
    plan_width.set(latched_.width);
    for (size_t f = 0; f < 2; ++f) {
      plan_points[f].X.set(latched_.finger[f].X.x);
      plan_points[f].Y.set(latched_.finger[f].X.y);
      plan_points[f].Z.set(latched_.finger[f].X.z);
    }
  }
  static constexpr size_t kMaxV = vision::GraspPlan::kMaxRegionPoints;
  Frames frames_;
  bool head_known_ = false;
  uint64_t frames_frame_ = ~uint64_t(0);  // the plan and head state the frame set was last written with
  bool frames_head_ = false;
  vision::GraspPlan latched_;
  cv::Point2d S_[kPadCells];
  cv::Point2d V_[kMaxV];
  double last_request_ = 0;
};

// ---- grasp.Controller --------------------------------------------------------------------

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
  SoElement sensor_losses{this, "sensor_losses", "", 0, "times the tactile data became invalid"};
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
    const double h = dt();
    const double grip = 0.5 * (force[0] + force[1]);
    const bool both = contact[0] > 0 && contact[1] > 0 && force[0] >= contact_force() && force[1] >= contact_force();
    const double width_mm = width() * 1000.0;
    auto regulate = [&] { opening_ -= force_gain() * (target_force() - grip) * h; };
    // Sensor loss: the tactile inputs mean nothing now. Keep the grip as it is (no regulation,
    // no correction, no opening) until fresh data returns, then resume.
    const bool tactile_ok = tactile_valid() >= 1;
    if (!tactile_ok && state_ != State::kSensorLost && state_ != State::kFail) {
      resume_ = state_ == State::kVerify ? State::kContact : state_;  // a pending measurement: again
      ++sensor_losses_;
      go(State::kSensorLost);
    }
    switch (state_) {
      case State::kWaitPlan:
        opening_ = max_opening_mm();
        if (plan_ok() >= 2 && width_mm > 1 && plan_alive() >= 1) {  // a stale plan is no plan
          if (!plan_good_) plan_good_ = true, good_since_ = now();
          if (to_seconds(now() - good_since_) >= plan_settle_s()) {
            opening_ = std::min(max_opening_mm(), width_mm + clearance_mm());
            plan_good_ = false;
            go(State::kApproach);
          }
        } else {
          plan_good_ = false;
        }
        break;
      case State::kApproach:
        opening_ -= close_speed() * h;
        if (both) go(State::kContact);
        else if (opening_ < width_mm - max_overtravel_mm() || opening_ <= 0) go(State::kFail);
        break;
      case State::kContact:
        regulate();
        if (!both && to_seconds(now() - since_) > 0.5) go(State::kFail);
        else if (std::abs(grip - target_force()) < 0.2 * target_force() && to_seconds(now() - since_) >= settle_s()) {
          measure_ += 1;
          go(State::kVerify);
        }
        break;
      case State::kVerify:
        regulate();
        if (match_seq() != measure_) break;  // waiting for the answer
        if (match_valid() < 1) {
          if (++remeasures_ > max_remeasures()) go(State::kFail);
          else go(State::kContact);
          break;
        }
        error_ = error();
        record();
        if (error_ <= tolerance_mm()) {
          go(State::kHold);
        } else if (hausdorff[0] > margin_px() || hausdorff[1] > margin_px()) {
          if (++remeasures_ > max_remeasures()) go(State::kFail);
          else go(State::kContact);  // the match is outside the margin: measure again
        } else {
          // move the pads onto the contacts (bounded step), released a little
          double du = cu(), dv = cv(), n = std::hypot(du, dv);
          double k = n > max_step_mm() ? max_step_mm() / n : 1.0;
          target_u_ = pos_u_ + k * du;
          target_v_ = pos_v_ + k * dv;
          opening_ += release_mm();
          ++corrections_;
          go(State::kCorrect);
        }
        break;
      case State::kCorrect: {
        pos_u_ = target_u_;
        pos_v_ = target_v_;
        if (std::abs(pos_u() - target_u_) < 0.05 && std::abs(pos_v() - target_v_) < 0.05) go(State::kApproach);
        break;
      }
      case State::kHold:
        regulate();
        if (!both) go(State::kFail);
        break;
      case State::kFail:
        opening_ = max_opening_mm();
        break;
      case State::kSensorLost:
        if (tactile_ok) go(resume_);  // opening_, pos_u_, pos_v_ and measure_ stay as they were
        break;
    }
    opening_ = std::clamp(opening_, 0.0, max_opening_mm());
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

MCA_REGISTER_MODULE(mca::grasp::TactileVisualMatcher, "grasp.TactileVisualMatcher",
                    "Hausdorff matching (eq. 14) of back-projected tactile contacts with the visual grasp region")
MCA_REGISTER_MODULE(mca::grasp::Controller, "grasp.Controller",
                    "grasp state machine: approach, contact, verify, correct, hold, fail, sensor_lost")
