// The `image` blackboard type (cv::Mat, preallocated to the configured size and format),
// registered by the vision module library: the framework itself knows no OpenCV.
#include <opencv2/core.hpp>

#include <cmath>

#include "mca/registry.h"

namespace mca {
namespace {

constexpr size_t kMaxImageBytes = size_t(64) << 20;  // one image (each slot holds one)

int image_format(const std::string& f, const BlackboardOptions& o) {
  if (f == "gray8") return CV_8UC1;
  if (f == "bgr8" || f == "rgb8") return CV_8UC3;
  if (f == "gray16") return CV_16UC1;
  if (f == "float32") return CV_32FC1;
  auto w = o.where.count("format") ? o.where.at("format") : o.board_where;
  throw ConfigError(w, "unknown image format '" + f + "'; known: gray8, bgr8, rgb8, gray16, float32");
}

std::unique_ptr<BlackboardBase> make_image(const std::string& name, BlackboardOptions& o) {
  const double w = o.take_number("width", 640), h = o.take_number("height", 480);
  const std::string f = o.take("format", "bgr8");
  o.reject_unknown(name, {"type", "width", "height", "format"});
  // Compared as doubles before any conversion: NaN or 1e30 never becomes an int.
  if (!(w >= 1) || !(h >= 1) || w > 16384 || h > 16384 || w != std::floor(w) || h != std::floor(h))
    throw ConfigError(o.board_where, "image blackboard '" + name + "' needs integer width and height in 1..16384");
  const int type = image_format(f, o);
  const double bytes = w * h * double(CV_ELEM_SIZE(type));
  if (bytes > double(kMaxImageBytes))
    throw ConfigError(o.board_where, "image blackboard '" + name + "' is too large: " + std::to_string(int(w)) + "x" +
                                         std::to_string(int(h)) + " " + f + " needs " +
                                         std::to_string((long long)(bytes) >> 20) + " MiB a slot; at most " +
                                         std::to_string(kMaxImageBytes >> 20) + " MiB");
  return std::make_unique<Blackboard<cv::Mat>>(name, [=](cv::Mat& m) { m.create(int(h), int(w), type); m = 0; });
}

const detail::BlackboardRegistrar image_reg(BlackboardType{
    "image", "cv::Mat image; options: width, height (pixels), format (gray8, bgr8, rgb8, gray16, float32)",
    std::type_index(typeid(cv::Mat)), &make_image});
}  // namespace
}  // namespace mca
