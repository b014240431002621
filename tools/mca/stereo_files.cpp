// The points file and the image list of `mca stereo-match` and `mca calibrate`.
#include "stereo_files.h"

#include "mca/error.h"
#include "vision/file_storage.h"
#include "vision/input_limits.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace mca::tool {

std::vector<cv::Point2d> read_points(const std::string& points, cv::Size image) {
  std::vector<cv::Point2d> pts;
  Status file = vision::check_input_file(points, vision::limits::kMaxTextFileBytes, "points file");
  if (!file) throw std::runtime_error(file.message());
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
  Status text = vision::check_text_file(file, vision::limits::kMaxTextFileBytes, "image list");
  if (!text) throw std::runtime_error(text.message());
  auto bound = [&](size_t n) {
    if (n > vision::limits::kMaxListEntries)
      throw std::runtime_error(file + ": more than " + std::to_string(vision::limits::kMaxListEntries) + " images");
  };
  std::string ext = fs::path(file).extension().string();
  if (ext == ".xml" || ext == ".yml" || ext == ".yaml") {
    // our own reader, not cv::FileStorage (which crashes or hangs on malformed text)
    vision::StorageNode root;
    try {
      root = vision::read_storage(file, "image list");
    } catch (const ConfigError& e) {
      throw std::runtime_error(e.what());
    }
    const char* expected = ": expected a sequence of file names (<imagelist> in XML, a list under a key in YAML)";
    if (!root.is_map() || root.items.empty()) throw std::runtime_error(file + expected);
    const vision::StorageNode& n = root.items.front().second;  // the first top-level node, as OpenCV's samples read it
    if (!n.is_seq()) throw std::runtime_error(file + ":" + std::to_string(n.line) + expected);
    bound(n.elements.size());
    std::vector<std::string> names;
    for (const auto& e : n.elements) {
      if (!e.is_scalar() || e.value.empty()) throw std::runtime_error(file + ":" + std::to_string(e.line) + ": expected a file name");
      names.push_back(e.value);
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
