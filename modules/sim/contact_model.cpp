// The true contacts of a gripper on the scene (contact_model.h).
#include "sim/contact_model.h"

#include <algorithm>

namespace mca::sim {

bool true_contacts(const StereoScene& scene, const cv::Vec3d target[2], double along_mm, double down_mm, FingerContacts& out) {
  out.width_mm = 0;
  out.planning_mm = -1;
  const cv::Matx33d R = scene.table_to_head_rotation();  // x_head = R x_table + t
  const cv::Vec3d t = scene.table_to_head_translation();
  const cv::Matx33d& K = scene.rig().M1;
  cv::Vec3d P[2];
  for (int f = 0; f < 2; ++f) {
    const cv::Vec3d& ph = target[f];
    P[f] = R.t() * (ph - t);
    // the planned point as the true left camera sees it (undistorted pixel), and the true
    // outline point that pixel's ray passes closest to, over all objects
    const cv::Point2d px(K(0, 0) * ph[0] / ph[2] + K(0, 1) * ph[1] / ph[2] + K(0, 2), K(1, 1) * ph[1] / ph[2] + K(1, 2));
    double best = 1e300;
    for (size_t i = 0; i < scene.spec().objects.size(); ++i) {
      double d = 0;
      cv::Point3d X = scene.silhouette_point(i, px, &d);
      if (d < best) best = d, out.truth[f] = R.t() * (cv::Vec3d(X.x, X.y, X.z) - t);
    }
    if (best > 0.01) return false;  // more than 1 cm off every outline: nothing to grasp there
  }
  const cv::Vec3d* T = out.truth;
  out.planning_mm = 0.5e3 * (cv::norm(T[0] - P[0]) + cv::norm(T[1] - P[1]));
  const cv::Vec3d z(0, 0, 1);
  cv::Vec3d x = P[1] - P[0];
  x[2] = 0;
  if (cv::norm(x) < 1e-6) return false;
  x *= 1.0 / cv::norm(x);
  const cv::Vec3d y = z.cross(x);
  for (int f = 0; f < 2; ++f) {
    // the finger centre: the commanded point, moved along the object and down
    const cv::Vec3d F = P[f] + 1e-3 * (along_mm * y - down_mm * z);
    const cv::Vec3d o = T[f] - F;
    out.cu[f] = 1e3 * o.dot(y);
    out.cv[f] = -1e3 * o.dot(z);
  }
  out.width_mm = std::max(0.0, 1e3 * (T[1] - T[0]).dot(x));
  return true;
}

}  // namespace mca::sim
