// Checks and helpers shared by `mca stereo-match` and `mca calibrate`: images read within the
// input limits, numeric options, output files, and a quantile for their summaries.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace mca::tool {

// An image with the limits of vision/input_limits.h: a regular file, a bounded size read
// from the header before decoding. Throws std::runtime_error.
cv::Mat read_gray(const std::string& path);
// A numeric option: finite and in [lo, hi], else "CMD: --NAME VALUE is not a number" (false).
bool check_option(const char* cmd, const char* name, double v, double lo, double hi);
// Output files must not be FIFOs (the writer would block) or directories. Throws std::runtime_error.
void check_output(const std::string& path, const std::string& what);
// The q-quantile of v (nearest rank); 0 for none.
double quantile(std::vector<double> v, double q);

}  // namespace mca::tool
