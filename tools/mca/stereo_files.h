// The input files of `mca stereo-match` and `mca calibrate`: the points file and the image
// list. Apart from the commands so that the fuzz targets (tests/fuzz/) can call them.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

namespace mca::tool {

// The points of a points file: one 'u v' (or 'u, v') per line, '#' comments, each inside
// the left image of size `image`. Throws std::runtime_error naming file and line.
std::vector<cv::Point2d> read_points(const std::string& points, cv::Size image);

// Pairs from an OpenCV <imagelist> (.xml, .yml, .yaml: left, right alternating) or a text
// file with 'left right' per line; relative names are taken next to the list. Throws
// std::runtime_error.
std::vector<std::pair<std::string, std::string>> read_list(const std::string& file);

}  // namespace mca::tool
