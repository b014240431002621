// Sub-pixel refinement of a window match (window mode, after the NCC peak): the left window
// around G_l is aligned onto the right image by Lucas-Kanade (Gauss-Newton, inverse
// compositional) under an affine warp with a gain and a bias, x -> G_r + t + (I + D) x and
// I_r -> a I_r + b. The NCC peak is found for a window that is only shifted; the two cameras
// see a surface under different angles, so its window is also sheared and scaled, and on a
// pattern that is not symmetric about the point (a chessboard corner next to the board's
// border) the shifted window's best place is up to a few pixels from the true one. The
// affine warp takes that in; its centre is the refined G_r, free in 2-D (it may leave L_r,
// and d_r, eq. 12, then says by how much).
#pragma once
#include <opencv2/core.hpp>
#include <vector>

namespace mca::vision {

class AffineRefiner {
 public:
  // left, right: 8-bit grey images (pixels as in the images, distorted); lp: G_l; rp: the
  // match to refine, replaced by the refined one on success. n: the window size (odd).
  // Succeeds when the iteration converges within max_shift px of rp, the warp neither flips
  // nor scales an axis by more than 2, every sample lies in the image and the aligned
  // window's NCC is no worse than the unwarped one's at rp. `ncc`: the aligned window's NCC
  // on success, else the unwarped n x n window's at rp (-2 when it does not fit or is flat),
  // so that two candidates can be compared either way. Allocates only when a larger window
  // than before is asked for.
  bool refine(const cv::Mat& left, cv::Point2d lp, const cv::Mat& right, cv::Point2d& rp, int n, double max_shift,
              double& ncc);
  // Makes room for windows up to n x n, so that no later refine() allocates.
  void reserve(int n) {
    for (auto* v : {&tmpl_, &warped_, &gx_, &gy_}) v->reserve(size_t(n) * size_t(n));
  }
 private:
  std::vector<double> tmpl_, warped_, gx_, gy_;  // the template, the warped window, the template's gradient
};

}  // namespace mca::vision
