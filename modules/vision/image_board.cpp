// The `image` blackboard type (cv::Mat, preallocated to the configured size and format),
// registered by the vision module library: the framework itself knows no OpenCV.
#include <opencv2/core.hpp>

#include "mca/registry.h"

namespace mca {
namespace {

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
  if (w < 1 || h < 1 || w > 16384 || h > 16384 || w != int(w) || h != int(h))
    throw ConfigError(o.board_where, "image blackboard '" + name + "' needs integer width and height in 1..16384");
  const int type = image_format(f, o);
  return std::make_unique<Blackboard<cv::Mat>>(name, [=](cv::Mat& m) { m.create(int(h), int(w), type); m = 0; });
}

const detail::BlackboardRegistrar image_reg(BlackboardType{
    "image", "cv::Mat image; options: width, height (pixels), format (gray8, bgr8, rgb8, gray16, float32)",
    std::type_index(typeid(cv::Mat)), &make_image});
}  // namespace
}  // namespace mca
