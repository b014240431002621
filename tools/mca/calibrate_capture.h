// `mca calibrate --capture LEFT RIGHT`: chessboard views from two live cameras (V4L2 devices or
// GStreamer pipelines, captured as vision.Camera captures them), paired by capture time and
// kept only when they add something: corners in both images, sharp, and not too like a view
// already kept. Progress on stderr; bounded by a timeout; Ctrl-C stops it cleanly.
#pragma once
#include <boost/program_options.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "calibrate_views.h"

namespace mca::tool {

struct CaptureOptions {
  std::vector<std::string> sources;  // left, right
  std::string size_text = "640x480";  // the images: the size of the part's image boards
  double fps = 0;                     // asked of a V4L2 device (0: the driver's choice)
  int views = 20;                     // views wanted
  double timeout_s = 120;
  double max_skew_ms = -1;  // < 0: half a frame period of the slower camera
  double min_move_px = 10;  // a view whose corners moved less than this from a kept one is too similar
  double max_blur_px = 5;   // edge width above which a board is blurred (cv::estimateChessboardSharpness)
};

// Exit codes besides 0 (written), 1 (error) and 2 (command line).
constexpr int kExitTimedOut = 3;
constexpr int kExitInterrupted = 130;

// The capture options, for --help and the command line.
void add_capture_options(boost::program_options::options_description& opts, CaptureOptions& o);
// Checks the options; prints what is wrong and returns false.
bool check_capture_options(const char* cmd, CaptureOptions& o, cv::Size& size);
// Collects views until o.views are kept. Returns 0 with `views` filled, or kExitTimedOut /
// kExitInterrupted after saying why on stderr. Throws std::runtime_error on a bad source.
int capture_views(const CaptureOptions& o, cv::Size size, cv::Size board, double square, const std::string& board_text,
                  BoardViews& views);

}  // namespace mca::tool
