// The fixed grasp of tools/robot_sim's arm on the true scene (robot_grasp.h).
#include "sim/robot_grasp.h"

#include "sim/contact_model.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace mca::sim {
namespace {

// Area centroid of a simple polygon (either orientation); the vertex mean when degenerate.
cv::Point2d area_centroid(const std::vector<cv::Point2d>& p) {
  double a = 0, cx = 0, cy = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const cv::Point2d& q = p[i];
    const cv::Point2d& r = p[(i + 1) % p.size()];
    const double c = q.x * r.y - r.x * q.y;
    a += c, cx += (q.x + r.x) * c, cy += (q.y + r.y) * c;
  }
  if (std::abs(a) < 1e-12) {
    cv::Point2d m(0, 0);
    for (const auto& q : p) m += q;
    return m * (1.0 / double(p.size()));
  }
  return {cx / (3 * a), cy / (3 * a)};
}

// The grasp at commanded points: sim.Gripper's contact model, a contact of its own per pad.
RobotGrasp at_points(const StereoScene& scene, const RobotGraspSpec& spec) {
  FingerContacts c;
  if (!true_contacts(scene, spec.points, spec.error_u_mm, spec.error_v_mm, c))
    throw std::invalid_argument("the commanded grasp points are more than 1 cm off every object's outline (or coincide)");
  RobotGrasp g;
  g.width_mm = c.width_mm;
  for (int f = 0; f < 2; ++f) g.cu_mm[f] = c.cu[f], g.cv_mm[f] = c.cv[f];
  g.planning_mm = c.planning_mm;
  const cv::Matx33d R = scene.table_to_head_rotation();
  const cv::Vec3d t = scene.table_to_head_translation();
  for (int f = 0; f < 2; ++f) {
    const cv::Vec3d h = R * c.truth[f] + t;
    g.contact[f] = {h[0], h[1], h[2]};
  }
  return g;
}

}  // namespace

double RobotGrasp::true_error_mm() const { return std::hypot(0.5 * (cu_mm[0] + cu_mm[1]), 0.5 * (cv_mm[0] + cv_mm[1])); }

RobotGrasp robot_grasp(const StereoScene& scene, const RobotGraspSpec& spec) {
  if (spec.at_points) return at_points(scene, spec);
  const auto& objects = scene.spec().objects;
  if (spec.object >= objects.size())
    throw std::invalid_argument("object " + std::to_string(spec.object) + " does not exist (the scene has " + std::to_string(objects.size()) + ")");
  const SceneObject& ob = objects[spec.object];
  const cv::Point2d c = area_centroid(ob.polygon);
  // the outline in a frame whose x axis is the closing line through the centroid
  const double a = spec.closing_deg * M_PI / 180, ca = std::cos(a), sa = std::sin(a);
  std::vector<cv::Point2d> q;
  for (const auto& p : ob.polygon) {
    const cv::Point2d d = p - c;
    q.emplace_back(ca * d.x + sa * d.y, -sa * d.x + ca * d.y);
  }
  double lo = -1e300, hi = 1e300, mn = 1e300, mx = -1e300;
  for (size_t i = 0; i < q.size(); ++i) {
    const cv::Point2d& p = q[i];
    const cv::Point2d& r = q[(i + 1) % q.size()];
    if ((p.y < 0) == (r.y < 0)) continue;  // the edge does not cross the line
    const double x = p.x + (0 - p.y) / (r.y - p.y) * (r.x - p.x);
    mn = std::min(mn, x), mx = std::max(mx, x);
    if (x <= 0) lo = std::max(lo, x);
    else hi = std::min(hi, x);
  }
  if (mn > mx) throw std::invalid_argument("the closing line misses object " + std::to_string(spec.object));
  if (lo < -1e299 || hi > 1e299) lo = mn, hi = mx;  // the centroid outside a non-convex outline
  RobotGrasp g;
  g.width_mm = 1e3 * (hi - lo);
  for (int f = 0; f < 2; ++f) g.cu_mm[f] = -spec.error_u_mm, g.cv_mm[f] = -spec.error_v_mm;
  const cv::Matx33d R = scene.table_to_head_rotation();
  const cv::Vec3d t = scene.table_to_head_translation();
  const double cs = std::cos(ob.yaw), sn = std::sin(ob.yaw);
  const double ends[2] = {lo, hi};
  for (int f = 0; f < 2; ++f) {
    const cv::Point2d o = c + cv::Point2d(ca * ends[f], sa * ends[f]);  // object frame
    const cv::Vec3d table(ob.x + cs * o.x - sn * o.y, ob.y + sn * o.x + cs * o.y, 0.5 * ob.height);
    const cv::Vec3d h = R * table + t;
    g.contact[f] = {h[0], h[1], h[2]};
  }
  return g;
}

}  // namespace mca::sim
