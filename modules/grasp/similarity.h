// The similarity TtoH between the tactile image and the visual image (paper section 3.2,
// eqs. 9-10): v = s R(alpha) t + [t_x, t_y], tactile points t (mm on the pad) to visual image
// points v (pixels). Eq. 10 as printed scales only the cosine terms; a similarity scales the
// whole rotation, which is what is used here.
//  - calibrated case: from the frames, by projecting the pad frame (TCS) into the image;
//  - otherwise: estimated from point pairs (least squares, Umeyama's closed form).
#pragma once
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

namespace mca::grasp {

struct Similarity2 {
  double s = 1, alpha = 0, tx = 0, ty = 0;
  cv::Point2d apply(cv::Point2d p) const {
    const double c = s * std::cos(alpha), n = s * std::sin(alpha);
    return {c * p.x - n * p.y + tx, n * p.x + c * p.y + ty};
  }
  cv::Point2d apply_vector(cv::Point2d p) const {  // rotation and scale only
    const double c = s * std::cos(alpha), n = s * std::sin(alpha);
    return {c * p.x - n * p.y, n * p.x + c * p.y};
  }
  Similarity2 inverse() const;
  cv::Matx33d matrix() const;  // eq. 10 (as a proper similarity)
};

// Least-squares similarity mapping `from` onto `to` (at least 2 distinct pairs).
Similarity2 estimate_similarity(const std::vector<cv::Point2d>& from, const std::vector<cv::Point2d>& to);
Similarity2 estimate_similarity(const cv::Point2d* from, const cv::Point2d* to, size_t n);  // no allocation

// Calibrated case: the pad frame T_hcs_tcs (metres, head frame) seen by a pinhole camera K;
// tactile coordinates in mm along the pad's x and y axes. Fits the similarity to the images
// of the pad centre and of points 10 mm along each axis.
Similarity2 tactile_to_image(const Eigen::Isometry3d& hcs_tcs, const cv::Matx33d& K);

}  // namespace mca::grasp
