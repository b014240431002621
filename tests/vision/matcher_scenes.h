// Scenes and figures shared by the matcher tests: the default scene with one object, and
// window matching of a grid of table points against the renderer's truth.
#pragma once
#include <map>
#include <sstream>
#include <string>

#include "sim/stereo_scene.h"
#include "vision/features.h"
#include "vision/stereo_matcher.h"

namespace mca::test {

using namespace mca::vision;

inline sim::SceneSpec scene_spec(double yaw_deg, bool l_shape) {
  sim::SceneSpec s;
  s.table_texture = 0.3;
  s.noise_sigma = 0;
  sim::SceneObject o;
  if (l_shape)
    o.polygon = {{-0.045, -0.035}, {0.045, -0.035}, {0.045, 0.0}, {0.0, 0.0}, {0.0, 0.035}, {-0.045, 0.035}};
  else
    o.polygon = {{-0.04, -0.03}, {0.04, -0.03}, {0.04, 0.03}, {-0.04, 0.03}};
  o.height = 0.02;
  o.yaw = yaw_deg * CV_PI / 180.0;
  o.texture = 0.2;
  s.objects.push_back(o);
  return s;
}

// Window matching of a grid of table points (away from the object) on a scene, against the
// renderer's truth: accepted, within 1 px of the true right point, and the reasons of the
// rejections. Precision is over every accepted match; coverage only over the points that
// have a match to find: a left point whose true right point lies so near the right image's
// border (or beyond it) that no window fits there is seen by the left camera alone, and
// rejecting it is right.
struct TableFigures {
  int points = 0, accepted = 0, within = 0;
  int matchable = 0, accepted_matchable = 0;  // points whose true right window lies in the image
  double d_r = 0, d_r_within = 0;  // the mean d_r of the accepted matches, of those within 1 px
  std::map<std::string, int> reasons;
  double precision() const { return accepted ? double(within) / accepted : 0; }
  double coverage() const { return matchable ? double(accepted_matchable) / matchable : 0; }
  std::string text() const {
    std::ostringstream s;
    s << points << " points, " << accepted << " accepted; " << matchable << " with their true match in the right image, "
      << accepted_matchable << " of them accepted (" << 100 * coverage() << " %); " << 100 * precision()
      << " % of them within 1 px, mean d_r " << d_r << " px; by reason:";
    for (const auto& [r, n] : reasons) s << " " << r << " " << n << ";";
    return s.str();
  }
};

// `rig`: the calibration the matcher believes (the scene's own by default); the truth is
// always the scene's.
inline TableFigures match_table(const sim::StereoScene& scene, const cv::Mat& L, const cv::Mat& R, const MatchParams& mp,
                         const StereoRig* rig = nullptr) {
  StereoMatcher m;
  m.set_rig(rig ? *rig : scene.rig());
  TableFigures f;
  std::vector<cv::Point2d> poly;
  for (auto& p : scene.top_outline(0)) poly.push_back(scene.rig().project_left(p));
  for (int v = 40; v < 440; v += 12)
    for (int u = 40; u < 600; u += 12) {
      const cv::Point2d q(u, v);
      bool near_object = false;
      for (const auto& p : poly) near_object |= cv::norm(p - q) < 120;
      if (near_object || point_in_polygon(poly, q)) continue;
      const cv::Point2d truth = scene.rig().project_right(scene.on_table(scene.rig().undistort_left(q)));
      PointMatch pm = m.match_window(L, R, q, mp);
      ++f.points;
      ++f.reasons[reason(pm.status)];
      // as the matcher's own window test: the window and its bilinear neighbours in the image
      const double h = (mp.window_px | 1) / 2;
      const bool matchable = truth.x - h >= 0 && truth.y - h >= 0 && truth.x + h < R.cols - 1 && truth.y + h < R.rows - 1;
      f.matchable += matchable;
      if (!pm.accepted) continue;
      ++f.accepted;
      f.accepted_matchable += matchable;
      const bool within = cv::norm(pm.right - truth) <= 1.0;
      f.within += within;
      f.d_r += pm.d_r;
      f.d_r_within += within ? pm.d_r : 0;
    }
  if (f.accepted) f.d_r /= f.accepted;
  if (f.within) f.d_r_within /= f.within;
  return f;
}

}  // namespace mca::test
