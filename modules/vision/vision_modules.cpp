// The vision layer as modules: vision.ObjectFeatures, vision.GraspPlanner and
// vision.StereoMatcher, and the blackboard types they exchange. Each keeps its buffers
// between frames: after the first frame nothing is allocated per cycle.
#include <array>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "mca/config.h"
#include "mca/registry.h"
#include "vision/opencv_threads.h"
#include "vision/boards.h"

namespace mca::vision {

// ---- vision.ObjectFeatures ------------------------------------------------------------

class ObjectFeaturesModule : public Module {
 public:
  BlackboardReader<cv::Mat> image{this, "image", "8-bit grey or BGR image"};
  BlackboardWriter<ObjectFeatures> features{this, "features", "V = {glist, gparam, com} (eq. 1)"};
  Parameter<int> grey_threshold{this, "grey_threshold", 0, ParamInfo().range(0, 255).unit("grey levels").describe("object/background boundary; 0 = Otsu per image").runtime()};
  Parameter<bool> dark_object{this, "dark_object", false, ParamInfo().describe("object darker than the background").runtime()};
  Parameter<double> min_area_px{this, "min_area_px", 400, ParamInfo().min(1).unit("px").describe("smallest object").runtime()};
  Parameter<double> epsilon_px{this, "epsilon_px", 1.5, ParamInfo().range(0.1, 20).unit("px").describe("polygon tolerance (Douglas-Peucker)").runtime()};
  Parameter<double> min_region_px{this, "min_region_px", 10, ParamInfo().min(0).unit("px").describe("shortest grasp region").runtime()};
  Parameter<bool> refine{this, "refine", true, ParamInfo().describe("sub-pixel edges from the grey levels").runtime()};

  SoElement found{this, "found", "", 0, "1 when an object was segmented"};
  SoElement com_u{this, "com_u", "px", 0, "centre of mass"};
  SoElement com_v{this, "com_v", "px"};
  SoElement area{this, "area", "px"};
  SoElement bbox_u{this, "bbox_u", "px", 0, "bounding box"};
  SoElement bbox_v{this, "bbox_v", "px"};
  SoElement bbox_w{this, "bbox_w", "px"};
  SoElement bbox_h{this, "bbox_h", "px"};
  SoElement regions{this, "regions", "", 0, "number of grasp regions"};
  SoElement threshold_used{this, "threshold", "", 0, "grey level used"};
  SoElement frame{this, "frame", "", 0, "image sequence number"};

  void configure() override {
    vision::run_opencv_on_calling_thread();
    features.for_each_buffer([](ObjectFeatures& f) { f.reserve(16384, 512); });
  }
  void sense() override {
    auto img = image.read();
    if (!img || img.sequence() == last_) return;
    last_ = img.sequence();
    const cv::Mat* g = &*img;
    if (img->type() == CV_8UC3) {
      cv::cvtColor(*img, gray_, cv::COLOR_BGR2GRAY);
      g = &gray_;
    } else if (img->type() != CV_8UC1) {
      throw std::runtime_error("image blackboard holds neither 8-bit grey nor BGR");
    }
    FeatureParams p;
    p.grey_threshold = grey_threshold();
    p.dark_object = dark_object();
    p.min_area_px = min_area_px();
    p.epsilon_px = epsilon_px();
    p.min_region_px = min_region_px();
    p.refine = refine();
    ObjectFeatures& f = features.begin_write();
    extractor_.extract(*g, p, f);
    f.frame = last_;
    features.commit(img.timestamp());
    found.set(f.found);
    com_u.set(f.com.x);
    com_v.set(f.com.y);
    area.set(f.area);
    bbox_u.set(f.bbox.x);
    bbox_v.set(f.bbox.y);
    bbox_w.set(f.bbox.width);
    bbox_h.set(f.bbox.height);
    regions.set(double(f.regions.size()));
    threshold_used.set(f.threshold);
    frame.set(double(last_));
  }

 private:
  FeatureExtractor extractor_;
  cv::Mat gray_;
  uint64_t last_ = 0;
};

// ---- vision.GraspPlanner ---------------------------------------------------------------

class GraspPlannerModule : public Module {
 public:
  // One contact point of the best grasp on SO: u<i>, v<i>.
  struct ContactOut {
    ContactOut(Module* m, size_t i)
        : u{m, indexed("u", i), "px", 0, i == 0 ? "contact points of the best grasp" : ""}, v{m, indexed("v", i), "px"} {}
    SoElement u, v;
  };

  BlackboardReader<ObjectFeatures> features{this, "features", "features of the left image"};
  BlackboardWriter<GraspList> grasps{this, "grasps", "valid grasps, best first"};
  Parameter<int> fingers{this, "fingers", 2, ParamInfo().range(2, 3).describe("k: 2 or 3 fingers").runtime()};
  Parameter<double> mu{this, "mu", 0.4, ParamInfo().range(0, 5).describe("Coulomb friction coefficient").runtime()};
  Parameter<int> samples{this, "samples", 9, ParamInfo().range(1, 64).describe("contact positions tried per region").runtime()};
  Parameter<double> edge_margin{this, "edge_margin", 0.1, ParamInfo().range(0, 0.45).describe("fraction of a region kept free at its ends").runtime()};
  Parameter<int> max_candidates{this, "max_candidates", 64, ParamInfo().range(1, 4096).describe("candidates kept")};

  SoElement valid{this, "valid", "", 0, "1 when a valid grasp exists"};
  SoElement quality{this, "quality", "", 0, "quality of the best grasp (0..1)"};
  SoElement fingers_used{this, "fingers"};
  std::array<ContactOut, 3> contacts{{{this, 0}, {this, 1}, {this, 2}}};
  SoElement candidates{this, "candidates", "", 0, "number of valid grasps"};
  SoElement theta{this, "theta", "rad", 0, "worst force angle of the best grasp"};

  void configure() override {
    vision::run_opencv_on_calling_thread();
    const size_t n = size_t(max_candidates());
    grasps.for_each_buffer([n](GraspList& g) { g.grasps.reserve(n); });
  }
  void sense() override {
    auto f = features.read();
    if (!f || f.sequence() == last_) return;
    last_ = f.sequence();
    PlannerParams p;
    p.fingers = fingers();
    p.mu = mu();
    p.samples = samples();
    p.edge_margin = edge_margin();
    p.max_candidates = size_t(max_candidates());
    GraspList& out = grasps.begin_write();
    plan_grasps(*f, p, out.grasps);
    out.frame = f->frame;
    grasps.commit(f.timestamp());
    const bool ok = !out.grasps.empty();
    valid.set(ok);
    candidates.set(double(out.grasps.size()));
    fingers_used.set(p.fingers);
    if (ok) {
      const GraspCandidate& b = out.grasps.front();
      quality.set(b.quality);
      theta.set(b.theta);
      for (size_t i = 0; i < contacts.size(); ++i) {
        const bool used = int(i) < b.k;
        contacts[i].u.set(used ? b.points[i].x : 0.0);
        contacts[i].v.set(used ? b.points[i].y : 0.0);
      }
    }
  }

 private:
  uint64_t last_ = 0;
};

// ---- vision.StereoMatcher --------------------------------------------------------------

class StereoMatcherModule : public Module {
 public:
  // The correspondence of grasp point i on SO: ur<i> vr<i> d_l<i> d_r<i> cost<i> ok<i> X<i> Y<i> Z<i>.
  struct PointOut {
    PointOut(Module* m, size_t i)
        : ur{m, indexed("ur", i), "px"}, vr{m, indexed("vr", i), "px"}, d_l{m, indexed("d_l", i), "px"},
          d_r{m, indexed("d_r", i), "px"}, cost{m, indexed("cost", i), "px"}, ok{m, indexed("ok", i), "px"},
          X{m, indexed("X", i), "m"}, Y{m, indexed("Y", i), "m"}, Z{m, indexed("Z", i), "m"} {}
    void set(const PointMatch& m) {
      ur.set(m.right.x);
      vr.set(m.right.y);
      d_l.set(m.d_l);
      d_r.set(m.d_r);
      cost.set(m.cost);
      ok.set(double(m.accepted));
      X.set(m.X.x);
      Y.set(m.X.y);
      Z.set(m.X.z);
    }
    void clear() {
      for (SoElement* e : {&ur, &vr, &d_l, &d_r, &cost, &ok, &X, &Y, &Z}) e->set(0.0);
    }
    SoElement ur, vr, d_l, d_r, cost, ok, X, Y, Z;
  };

  BlackboardReader<cv::Mat> left_image{this, "left_image"};
  BlackboardReader<cv::Mat> right_image{this, "right_image"};
  BlackboardReader<ObjectFeatures> left_features{this, "left_features"};
  BlackboardReader<ObjectFeatures> right_features{this, "right_features"};
  BlackboardReader<GraspList> grasps{this, "grasps"};
  BlackboardWriter<StereoMatches> matches{this, "matches", "correspondences of the best grasp"};
  Parameter<std::string> calibration{this, "calibration", "", ParamInfo().file().describe("stereo calibration file (M1 D1 M2 D2 R T), or intrinsics.yml,extrinsics.yml")};
  EnumParameter<MatchMode> mode{this, "mode", MatchMode::kContour, {{"contour", MatchMode::kContour}, {"window", MatchMode::kWindow}},
                                ParamInfo().describe("contour: L_r meets the right contour (the paper); window: NCC along L_r").runtime()};
  Parameter<int> window_px{this, "window_px", 7, ParamInfo().range(3, 51).unit("px").describe("NCC window size (odd)").runtime()};
  Parameter<double> max_deviation_px{this, "max_deviation_px", 2.0, ParamInfo().min(0).unit("px").describe("t: largest accepted d_l, d_r (eq. 12)").runtime()};
  Parameter<bool> lr_check{this, "lr_check", true, ParamInfo().describe("window mode: left-right consistency").runtime()};
  Parameter<double> lr_tolerance{this, "lr_tolerance", 1.0, ParamInfo().min(0).unit("px").runtime()};
  Parameter<double> zmin{this, "zmin", 0.2, ParamInfo().min(0).unit("m").describe("window mode: nearest depth searched; 0 = just in front of both cameras").runtime()};
  Parameter<double> zmax{this, "zmax", 10.0, ParamInfo().min(0).unit("m").describe("window mode: farthest depth searched; 0 = no limit").runtime()};
  Parameter<double> min_score{this, "min_score", 0.5, ParamInfo().range(-1, 1).describe("lowest accepted NCC").runtime()};
  Parameter<double> uniqueness{this, "uniqueness", 0.02, ParamInfo().range(0, 2).describe("window mode: ambiguous when the best NCC beats the best outside its peak by at most this").runtime()};
  Parameter<double> min_texture{this, "min_texture", 2.0, ParamInfo().range(0, 255).unit("grey levels").describe("window mode: lowest standard deviation of the left window").runtime()};
  Parameter<double> band_px{this, "band_px", 2.0, ParamInfo().range(0, kMaxBandPx).unit("px").describe("window mode: G_r is sought up to this far from L_r (the calibration's error; 0: on L_r)").runtime()};
  Parameter<bool> affine{this, "affine", true, ParamInfo().describe("window mode: refine G_r by an affine alignment of the window, which also decides between two close peaks").runtime()};

  SoElement accepted{this, "accepted", "", 0, "accepted grasp points"};
  SoElement total_cost{this, "total_cost", "px^2", 0, "sum of C over the points (eq. 13)"};
  SoElement frame{this, "frame", "", 0, "image sequence number"};
  SoElement width{this, "width", "m", 0, "distance of the first two 3-D grasp points"};
  std::array<PointOut, 3> grasp_points{{{this, 0}, {this, 1}, {this, 2}}};

  void configure() override {
    vision::run_opencv_on_calling_thread();
    if (calibration().empty()) throw ConfigError("parameter 'calibration' is required (a stereo calibration file)");
    if (zmax() > 0 && zmin() >= zmax())
      throw ConfigError("parameters zmin " + zmin.value_text() + " and zmax " + zmax.value_text() +
                        ": the depth range needs zmin < zmax (zmax 0: no far limit)");
    matcher_.set_rig(load_calibration(calibration(), calibration.base_dir()));
    matches.for_each_buffer([](StereoMatches& m) { m.points.reserve(3); });
  }
  void sense() override {
    auto g = grasps.read();
    if (!g || g.sequence() == last_) return;
    auto lf = left_features.read();
    auto rf = right_features.read();
    if (!lf || !rf || lf->frame != g->frame || rf->frame != g->frame) return;  // wait for a consistent pair
    last_ = g.sequence();
    MatchParams p;
    p.mode = mode();
    p.window_px = window_px();
    p.max_deviation_px = max_deviation_px();
    p.lr_check = lr_check();
    p.lr_tolerance = lr_tolerance();
    p.zmin = zmin();
    p.zmax = zmax();
    p.min_score = min_score();
    p.uniqueness = uniqueness();
    p.min_texture = min_texture();
    p.band_px = band_px();
    p.affine = affine();
    StereoMatches& out = matches.begin_write();
    out.points.clear();
    out.frame = g->frame;
    out.max_deviation_px = p.max_deviation_px;
    out.K = matcher_.rig().M1;
    out.F = matcher_.rig().F;
    out.grasp_index = g->grasps.empty() ? -1 : 0;
    if (!g->grasps.empty()) {
      const GraspCandidate& best = g->grasps.front();
      BlackboardRead<cv::Mat> li, ri;
      if (p.mode == MatchMode::kWindow) {
        li = left_image.read();
        ri = right_image.read();
      }
      for (int i = 0; i < best.k; ++i) {
        if (p.mode == MatchMode::kWindow && li && ri)
          out.points.push_back(matcher_.match_window(*li, *ri, best.points[i], p));
        else
          out.points.push_back(matcher_.match_contour(*lf, *rf, best.points[i], best.regions[i], p));
      }
    }
    matches.commit(g.timestamp());
    double n_accepted = 0, total = 0;
    for (size_t i = 0; i < grasp_points.size(); ++i) {
      if (i < out.points.size()) {
        const PointMatch& m = out.points[i];
        n_accepted += m.accepted;
        total += m.cost;
        grasp_points[i].set(m);
      } else {
        grasp_points[i].clear();
      }
    }
    accepted.set(n_accepted);
    width.set(out.points.size() >= 2 ? cv::norm(out.points[0].X - out.points[1].X) : 0.0);
    total_cost.set(total);
    frame.set(double(out.frame));
  }
  // The paper's Table 1 for the last matched frame.
  void report(std::ostream& out) const override {
    auto m = matches.typed()->read();
    if (!m) {
      out << path() << ": no stereo pair was matched\n";
      return;
    }
    out << "\n" << path() << ": grasp point correspondences (paper Table 1), frame " << m->frame
        << ", threshold t = " << m->max_deviation_px << " px (maximum deviation), mode " << mode.value_text() << "\n";
    out << "  point  left grasp (x_l, y_l)      d_l   right grasp (x_r, y_r)      d_r         C  accepted  3-D point (m)\n";
    for (size_t i = 0; i < m->points.size(); ++i) {
      const PointMatch& p = m->points[i];
      out << "  G" << i + 1 << "    " << std::fixed << std::setprecision(3) << std::setw(8) << p.left.x << " " << std::setw(8)
          << p.left.y << "  " << std::setw(7) << p.d_l << "    " << std::setw(8) << p.right.x << " " << std::setw(8) << p.right.y
          << "  " << std::setw(7) << p.d_r << "  " << std::setw(8) << std::setprecision(4) << p.cost << "  "
          << (p.accepted ? "yes     " : "no      ") << std::setprecision(4) << "(" << p.X.x << ", " << p.X.y << ", " << p.X.z
          << ")" << (p.accepted ? "" : std::string("  ") + to_string(p.status)) << "\n";
    }
    out << std::defaultfloat;
  }

 private:
  StereoMatcher matcher_;
  uint64_t last_ = 0;
};

}  // namespace mca::vision

MCA_REGISTER_MODULE(mca::vision::ObjectFeaturesModule, "vision.ObjectFeatures",
                    "segmentation, contour and grasp regions of one object: V = {glist, gparam, com} (eq. 1)")
MCA_REGISTER_MODULE(mca::vision::GraspPlannerModule, "vision.GraspPlanner",
                    "k-finger grasps by force closure with friction mu, ranked by quality (section 4.1)")
MCA_REGISTER_MODULE(mca::vision::StereoMatcherModule, "vision.StereoMatcher",
                    "grasp point correspondences along epipolar lines, d_l, d_r, C, 3-D points (eqs. 11-13)")
MCA_REGISTER_BLACKBOARD_TYPE(mca::vision::ObjectFeatures, "object_features", "vision::ObjectFeatures (eq. 1's V)")
MCA_REGISTER_BLACKBOARD_TYPE(mca::vision::GraspList, "grasp_candidates", "vision::GraspList: planned grasps, best first")
MCA_REGISTER_BLACKBOARD_TYPE(mca::vision::StereoMatches, "stereo_matches", "vision::StereoMatches: correspondences per finger")
