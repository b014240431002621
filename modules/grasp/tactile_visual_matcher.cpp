// grasp.TactileVisualMatcher (section 4.2): on request, back-projects each pad's contact area
// S (its pressure above the threshold, sampled between the cells) through TtoH (eqs. 9-10,
// from the frames) into the left image and matches it with the visual grasp region V around
// the planned grasp point by the Hausdorff distance (eq. 14), searching the offset over a
// 7 x 7 window; the offset is the grasp error.
#include <algorithm>
#include <array>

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
namespace {

constexpr int kPadRows = 7, kPadCols = 8, kPadCells = kPadRows * kPadCols;
// S samples the pad's pressure between the cell centres at a quarter of the pitch (finer than
// a pixel of the image at the head's working distance; at a third the match still moved
// noticeably with the force)
constexpr int kSub = 4;
constexpr int kSampleRows = (kPadRows - 1) * kSub + 1, kSampleCols = (kPadCols - 1) * kSub + 1;
constexpr int kMaxS = kSampleRows * kSampleCols;

}  // namespace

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
  Parameter<double> threshold_counts{this, "threshold_counts", 50, ParamInfo().range(0, 4095).unit("counts").describe("contact threshold: pressure above it (interpolated between the cells) is in contact").runtime()};
  Parameter<double> pitch_mm{this, "pitch_mm", 3.8, ParamInfo().min(0.01).unit("mm").runtime()};
  EnumParameter<HausdorffMetric> metric{this, "metric", HausdorffMetric::kMean, {{"mean", HausdorffMetric::kMean}, {"max", HausdorffMetric::kMax}},
                                        ParamInfo().describe("max: eq. 14 as written; mean: its max replaced by the mean (modified Hausdorff), "
                                                             "which localises a contact area along a contour line").runtime()};
  Parameter<double> budget_pairs{this, "budget_pairs", 1e6, ParamInfo().min(1e3).describe(
      "point pairs compared per cycle at most: a measurement that needs more, a large "
      "contact area, is spread over cycles").runtime()};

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
    pending_ = false;
    head_known_ = frames_.has_head;
    frames_frame_ = ~uint64_t(0);
  }
  void sense() override {
    if (!head_known_) learn_head_pose();
    // Latch: while no grasp is under way, follow the newest plan record; during a grasp keep
    // the one it started on. Copying the fixed-size record does not allocate.
    if (hold() < 1) {
      if (auto p = plan.read(); p && p->frame != latched_.frame) latched_ = *p;
    }
    publish_plan();
    publish_frames();
    const double request = measure();
    if (request != last_request_) {
      last_request_ = request;
      start_measurement();
    }
    if (pending_) continue_measurement();
  }

 private:
  // The world's head pose, once it is published.
  void learn_head_pose() {
    auto w = world.read();
    if (!w || !w->scene) return;
    const cv::Matx33d R = w->scene->table_to_head_rotation();  // x_head = R x_table + t
    const cv::Vec3d t = w->scene->table_to_head_translation();
    Eigen::Matrix3d Rh;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Rh(r, c) = R(c, r);  // the head's axes in the table frame: R^T
    frames_.wcs_hcs.linear() = Rh;
    frames_.wcs_hcs.translation() = -Rh * Eigen::Vector3d(t[0], t[1], t[2]);
    head_known_ = true;
  }
  // One measurement: both fingers matched, their mean contact offset is the grasp error. It
  // starts here: the contact areas S and the regions V, and the offset searches, which
  // continue_measurement() runs within the cycle's budget. A measurement that cannot be
  // made (no plan, no contact, no region points) is answered at once, invalid.
  void start_measurement() {
    pending_ = false;
    bool ok = latched_.ok() && head_known_;
    Eigen::Isometry3d gcs[2];
    if (!gripper_frames(gcs)) ok = false;
    for (int f = 0; f < 2 && ok; ++f) ok = prepare_finger(f, gcs[f]);
    if (!ok) {
      valid.set(0);
      seq.set(last_request_);
      return;
    }
    for (int f = 0; f < 2; ++f) search_[f].begin(S_[f], ns_[f], V_[f], nv_[f], window() / 2, 1.0, metric());
    pending_ = true;
  }
  void continue_measurement() {
    double left = budget_pairs();
    for (auto& s : search_)
      if (!s.done() && left > 0) left -= s.advance(left);
    if (!search_[0].done() || !search_[1].done()) return;
    pending_ = false;
    double su = 0, sv = 0;
    for (int f = 0; f < 2; ++f) {
      const OffsetMatch& m = search_[f].result();
      // S + offset = V: the contact sits at -offset from the planned point, in pad mm
      const cv::Point2d c = tth_[f].inverse().apply_vector(-m.offset);
      FingerOut& out = fingers[size_t(f)];
      out.cu.set(c.x);
      out.cv.set(c.y);
      out.error.set(std::hypot(c.x, c.y));
      out.hausdorff.set(m.distance);
      out.at_border.set(m.at_border);
      su += c.x;
      sv += c.y;
    }
    valid.set(1);
    cu.set(su / 2);
    cv.set(sv / 2);
    error.set(std::hypot(su / 2, sv / 2));
    seq.set(last_request_);
  }
  // Finger f's contact area S and the plan's grasp region V around it, in the left image.
  // False when the pad has no contact or the plan no region points.
  bool prepare_finger(int f, const Eigen::Isometry3d& hcs_gcs) {
    // TtoH, eq. 10, with the left camera matrix the plan's 3-D points were computed with
    tth_[f] = tactile_to_image(frames_.hcs_tcs(hcs_gcs, f), latched_.K);
    cv::Point2d mean;
    ns_[f] = contact_points(f, tth_[f], mean);
    fingers[size_t(f)].contact.set(ns_[f] > 0);
    if (!ns_[f]) return false;
    nv_[f] = region_points(f, latched_.finger[f], tth_[f], mean);
    return nv_[f] > 0;  // a plan without region points: nothing to match against
  }
  // S: finger f's contact area back-projected into the left image; its mean in mean. The
  // pressure is interpolated bilinearly between the cell centres at a quarter of the pitch,
  // and every sample above the threshold is a point of S. With the cell centres alone, S
  // would change by a whole cell (3.8 mm) each time the force pushes one more cell over the
  // threshold, and the best offset would jump with it, by as much as a cell, between two
  // nearly equal forces; the sampled area grows and moves with the force smoothly.
  size_t contact_points(int f, const Similarity2& tth, cv::Point2d& mean) {
    auto cell = [&](int r, int c) { return double(cells[size_t(f * kPadCells + r * kPadCols + c)]); };
    size_t ns = 0;
    for (int i = 0; i < kSampleRows; ++i) {
      const int r = std::min(i / kSub, kPadRows - 2);
      const double b = double(i - r * kSub) / kSub;
      for (int j = 0; j < kSampleCols; ++j) {
        const int c = std::min(j / kSub, kPadCols - 2);
        const double a = double(j - c * kSub) / kSub;
        const double p = (1 - b) * ((1 - a) * cell(r, c) + a * cell(r, c + 1)) + b * ((1 - a) * cell(r + 1, c) + a * cell(r + 1, c + 1));
        if (!(p > threshold_counts())) continue;
        const cv::Point2d pad((double(j) / kSub - (kPadCols - 1) / 2.0) * pitch_mm(), (double(i) / kSub - (kPadRows - 1) / 2.0) * pitch_mm());
        S_[f][ns] = tth.apply(pad);
        mean += S_[f][ns++];
      }
    }
    if (ns) mean *= 1.0 / double(ns);
    return ns;
  }
  // V: the grasp region's contour points (section 4.3) around the planned point g, as far
  // along the contour as S extends along it (at least half a cell): the segment of the
  // real contour that the contact should cover when the finger sits on g. The contour
  // runs in its own direction in the image (perpendicular to the region's normal), not
  // along the pad's axes.
  size_t region_points(int f, const vision::GraspPlan::Finger& pf, const Similarity2& tth, cv::Point2d mean) {
    const cv::Point2d g = pf.left;
    const double nn = std::hypot(pf.normal.x, pf.normal.y);
    const cv::Point2d along = nn > 0 ? cv::Point2d(-pf.normal.y / nn, pf.normal.x / nn) : tth.apply_vector({1, 0}) * (1.0 / tth.s);
    double extent = 0;
    for (size_t i = 0; i < ns_[f]; ++i) extent = std::max(extent, std::abs((S_[f][i] - mean).dot(along)));
    extent = std::max(extent, 0.5 * pitch_mm() * tth.s);
    size_t nv = 0;
    for (int i = 0; i < pf.region_points; ++i)
      if (std::abs((pf.region[i] - g).dot(along)) <= extent) V_[f][nv++] = pf.region[i];
    return nv;
  }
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
  cv::Point2d S_[2][kMaxS];
  cv::Point2d V_[2][kMaxV];
  size_t ns_[2] = {0, 0}, nv_[2] = {0, 0};
  Similarity2 tth_[2];
  OffsetSearch search_[2];
  bool pending_ = false;  // a measurement under way: its searches continue next cycle
  double last_request_ = 0;
};

}  // namespace mca::grasp

MCA_REGISTER_MODULE(mca::grasp::TactileVisualMatcher, "grasp.TactileVisualMatcher",
                    "Hausdorff matching (eq. 14) of back-projected tactile contacts with the visual grasp region")
