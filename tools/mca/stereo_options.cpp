// Checks and helpers shared by the stereo commands (stereo_options.h).
#include "stereo_options.h"

#include <algorithm>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "vision/input_limits.h"

namespace mca::tool {

cv::Mat read_gray(const std::string& path) {
  Result<cv::Mat> m = vision::read_image(path, cv::IMREAD_GRAYSCALE);
  if (!m) throw std::runtime_error(m.message());
  return std::move(*m);
}

bool check_option(const char* cmd, const char* name, double v, double lo, double hi) {
  Status in_range = vision::check_number(v, lo, hi);
  if (in_range) return true;
  std::cerr << cmd << ": --" << name << " " << v << " " << in_range.message() << "\n";
  return false;
}

void check_output(const std::string& path, const std::string& what) {
  if (Status writable = vision::check_output_file(path, what); !writable) throw std::runtime_error(writable.message());
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t i = size_t(std::clamp(q, 0.0, 1.0) * double(v.size() - 1) + 0.5);
  return v[i];
}

}  // namespace mca::tool
