// The chessboard views of a stereo calibration and what `mca calibrate` does with them, shared
// by its two sources of views: image files (calibrate_cmd.cpp) and two live cameras
// (calibrate_capture.cpp). Both find the corners alike, calibrate alike and write the same file.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vision/stereo_rig.h"

namespace mca::tool {

// Inner corners per row and column of a board: 2..kMaxBoardSide.
constexpr int kMaxBoardSide = 100;
// --board "9x6"; false when the text is not of that form.
bool parse_board(const std::string& text, cv::Size& board);

// The chessboard corners of the usable pairs, with the board's 3-D corners for each.
struct BoardViews {
  std::vector<std::vector<cv::Point2f>> left, right;
  std::vector<std::vector<cv::Point3f>> object;
  cv::Size size;     // of the images (all pairs alike)
  int rejected = 0;  // pairs without a usable board
};

// The board's corners in its own plane (z = 0), `square` apart, row by row.
std::vector<cv::Point3f> board_corners(cv::Size board, double square);
// Finds the board's inner corners in a grey image and refines them to sub-pixel. `fast`
// first checks cheaply whether a board can be there at all (for live frames, most of
// which show none); it finds the same corners when there is one.
bool find_corners(const cv::Mat& gray, cv::Size board, std::vector<cv::Point2f>& corners, bool fast);

struct Calibration {
  vision::StereoRig rig;  // F from eqs. 6-8
  double rms = 0;         // RMS reprojection error of the pair, px
  double f_diff = 0;      // largest difference of F to stereoCalibrate's F (unit-norm matrices)
};

// Calibrates each camera, then the pair (progress on stderr).
Calibration calibrate_pair(const BoardViews& v);
// The figures on stdout: pairs, RMS, and the epipolar distances of all corners, with how
// many exceed `threshold` px, and where the file was written.
void report_calibration(const BoardViews& v, const Calibration& c, double threshold, const std::string& out);

}  // namespace mca::tool
