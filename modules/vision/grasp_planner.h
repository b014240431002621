// Grasp planning on the object contour (paper section 4.1): valid k-finger grasps
// (k = 2 or 3) by force closure with Coulomb friction mu, ranked by a quality measure.
//
// Validity (Nguyen's geometric force-closure conditions, friction cones of half-angle
// alpha = atan(mu) around the inward normals):
//   k = 2: the grasp line p1-p2 lies inside both friction cones. With mu = 0 only exactly
//          opposed contacts qualify (antiparallel normals along the grasp line).
//   k = 3: a point x (the force focus) lies inside all three cones and the three
//          directions x - p_i positively span the plane (their forces can sum to zero).
//          With mu = 0 the three normals must be concurrent.
// Both also require the grasp lines (p1-p2, or each p_i-x) to run inside the object, which
// rejects grasps across the notch of a non-convex shape.
//
// Quality Q in [0, 1] (README "Grasp quality"):
//   Q = 0.5 * (alpha - theta) / alpha  +  0.5 * (1 - min(1, d_com / r))
// theta: the largest angle between a finger's force and its inward normal (how deep inside
// the cones the grasp is; the first term is 1 for mu = 0), d_com: distance of the centre of
// mass from the grasp line (k = 2) or from the force focus (k = 3), r = sqrt(area / pi).
// A grasp through the centre of mass, deep inside its friction cones, scores 1.
#pragma once
#include <opencv2/core.hpp>
#include <vector>

#include "vision/features.h"

namespace mca::vision {

struct GraspCandidate {
  int k = 2;
  cv::Point2d points[3];   // contact points (u, v), image pixels
  int regions[3] = {-1, -1, -1};
  cv::Point2d focus;       // k = 3: where the finger forces meet; k = 2: mid point
  double theta = 0;        // rad, worst force-to-normal angle
  double com_distance = 0; // px
  double quality = 0;
};

struct PlannerParams {
  int fingers = 2;
  double mu = 0.4;
  int samples = 9;            // contact positions tried per grasp region (k = 3: ceil(samples / 2))
  double edge_margin = 0.1;   // fraction of a region kept free at each end (corners)
  size_t max_candidates = 64;
};

// All valid grasps, best first (at most max_candidates). `out` keeps its capacity.
void plan_grasps(const ObjectFeatures& f, const PlannerParams& p, std::vector<GraspCandidate>& out);

}  // namespace mca::vision
