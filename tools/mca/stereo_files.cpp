// The points file and the image list of `mca stereo-match` and `mca calibrate`.
#include "stereo_files.h"

#include "vision/input_limits.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace mca::tool {

std::vector<cv::Point2d> read_points(const std::string& points, cv::Size image) {
  std::vector<cv::Point2d> pts;
  std::string why = vision::check_input_file(points, vision::limits::kMaxTextFileBytes, "points file");
  if (!why.empty()) throw std::runtime_error(why);
  std::ifstream in(points);
  if (!in) throw std::runtime_error("cannot read points file '" + points + "'");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    size_t h = line.find('#');
    if (h != std::string::npos) line.resize(h);
    if (line.find_first_not_of(" \t\r,") == std::string::npos) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    double u, v;
    std::string rest;
    if (!(ss >> u >> v) || (ss >> rest))
      throw std::runtime_error(points + ":" + std::to_string(n) + ": expected 'u v' (two numbers), got '" + line + "'");
    if (u < 0 || v < 0 || u > image.width - 1 || v > image.height - 1)
      throw std::runtime_error(points + ":" + std::to_string(n) + ": point (" + std::to_string(u) + ", " + std::to_string(v) +
                               ") is outside the " + std::to_string(image.width) + "x" + std::to_string(image.height) + " left image");
    if (pts.size() >= vision::limits::kMaxPoints)
      throw std::runtime_error(points + ": more than " + std::to_string(vision::limits::kMaxPoints) + " points");
    pts.emplace_back(u, v);
  }
  if (pts.empty()) throw std::runtime_error("points file '" + points + "' holds no point");
  return pts;
}

std::vector<std::pair<std::string, std::string>> read_list(const std::string& file) {
  std::vector<std::pair<std::string, std::string>> pairs;
  fs::path base = fs::path(file).parent_path();
  auto full = [&](const std::string& n) { return fs::path(n).is_absolute() ? n : (base / n).string(); };
  std::string why = vision::check_text_file(file, vision::limits::kMaxTextFileBytes, "image list");
  if (!why.empty()) throw std::runtime_error(why);
  auto bound = [&](size_t n) {
    if (n > vision::limits::kMaxListEntries)
      throw std::runtime_error(file + ": more than " + std::to_string(vision::limits::kMaxListEntries) + " images");
  };
  std::string ext = fs::path(file).extension().string();
  if (ext == ".xml" || ext == ".yml" || ext == ".yaml") {
    cv::FileStorage fs;
    try {
      fs.open(file, cv::FileStorage::READ);
    } catch (const cv::Exception& e) {
      throw std::runtime_error("cannot parse image list '" + file + "': " + e.what());
    }
    if (!fs.isOpened()) throw std::runtime_error("cannot read image list '" + file + "'");
    cv::FileNode n = fs.getFirstTopLevelNode();
    if (n.type() != cv::FileNode::SEQ) throw std::runtime_error(file + ": expected a sequence of file names (<imagelist>)");
    bound(n.size());
    std::vector<std::string> names;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!(*it).isString()) throw std::runtime_error(file + ": expected a sequence of file names (<imagelist>)");
      names.push_back(std::string(*it));
    }
    if (names.size() % 2) throw std::runtime_error(file + ": an odd number of images; expected left, right pairs");
    for (size_t i = 0; i < names.size(); i += 2) pairs.emplace_back(full(names[i]), full(names[i + 1]));
  } else {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read image list '" + file + "'");
    std::string line;
    for (int k = 1; std::getline(in, line); ++k) {
      if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
      std::istringstream ss(line);
      std::string a, b;
      if (!(ss >> a >> b)) throw std::runtime_error(file + ":" + std::to_string(k) + ": expected 'left right' image names");
      pairs.emplace_back(full(a), full(b));
      bound(2 * pairs.size());
    }
  }
  return pairs;
}

}  // namespace mca::tool
