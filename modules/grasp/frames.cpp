#include "grasp/frames.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "mca/error.h"
#include "vision/input_limits.h"

namespace mca::grasp {

static Eigen::Isometry3d pose(const YAML::Node& n, const std::string& file, const std::string& key) {
  auto at = [&](const YAML::Node& x) { return SourceLocation{file, x.Mark().line + 1, x.Mark().column + 1}; };
  if (!n.IsMap()) throw ConfigError(at(n), "frame '" + key + "' must be {translation: [x, y, z], rotation | rpy_deg: ...}");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  auto vec = [&](const YAML::Node& v, size_t size, const char* what) {
    if (!v.IsSequence() || v.size() != size)
      throw ConfigError(at(v), "frame '" + key + "': '" + what + "' needs " + std::to_string(size) + " numbers");
    std::vector<double> out;
    for (const auto& x : v) {
      double v;
      try {
        v = x.as<double>();
      } catch (const YAML::Exception&) {
        throw ConfigError(at(x), "frame '" + key + "': '" + what + "' expects numbers");
      }
      // NaN, inf or 1e300 would make every pose computed from the frame NaN
      Status in_range = vision::check_number(v, -1e6, 1e6);
      if (!in_range)
        throw ConfigError(at(x), "frame '" + key + "': '" + what + "': " + x.Scalar() + " " + in_range.message());
      out.push_back(v);
    }
    return out;
  };
  if (n["translation"]) {
    auto t = vec(n["translation"], 3, "translation");
    T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  }
  if (n["rotation"]) {
    auto r = vec(n["rotation"], 9, "rotation");
    Eigen::Matrix3d R;
    R << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0)
      throw ConfigError(at(n["rotation"]), "frame '" + key + "': rotation is not orthonormal with det +1");
    T.linear() = R;
  } else if (n["rpy_deg"]) {
    auto r = vec(n["rpy_deg"], 3, "rpy_deg");
    const double k = M_PI / 180.0;
    T.linear() = (Eigen::AngleAxisd(r[2] * k, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(r[1] * k, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(r[0] * k, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  }
  return T;
}

Frames Frames::load(const std::string& path) {
  YAML::Node root;
  // a FIFO or device would block the YAML reader, a huge file would be read whole
  if (Status file = vision::check_input_file(path, vision::limits::kMaxTextFileBytes, "frames file"); !file) {
    const std::string& why = file.message();
    if (why.find("does not exist") != std::string::npos) throw ConfigError(SourceLocation{path, 0, 0}, "cannot read frames file (it does not exist)");
    throw ConfigError(SourceLocation{path, 0, 0}, "cannot read frames file: " + why);
  }
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(SourceLocation{path, 0, 0}, "cannot read frames file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(SourceLocation{path, e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(SourceLocation{path, 1, 1}, "a frames file is a mapping of frames (wcs_hcs, wcs_ocs, gcs_tcs_0, gcs_tcs_1)");
  Frames f;
  const char* keys[] = {"wcs_hcs", "wcs_ocs", "gcs_tcs_0", "gcs_tcs_1"};
  for (auto it = root.begin(); it != root.end(); ++it) {
    std::string k = it->first.Scalar();
    if (std::find(std::begin(keys), std::end(keys), k) == std::end(keys))
      throw ConfigError(SourceLocation{path, it->first.Mark().line + 1, it->first.Mark().column + 1},
                        "unknown frame '" + k + "'; known: wcs_hcs, wcs_ocs, gcs_tcs_0, gcs_tcs_1");
  }
  if (root["wcs_hcs"]) {
    f.wcs_hcs = pose(root["wcs_hcs"], path, "wcs_hcs");
    f.has_head = true;
    for (auto it = root.begin(); it != root.end(); ++it)  // the key's line
      if (it->first.Scalar() == "wcs_hcs") f.head_where = SourceLocation{path, it->first.Mark().line + 1, it->first.Mark().column + 1};
  }
  if (root["wcs_ocs"]) f.wcs_ocs = pose(root["wcs_ocs"], path, "wcs_ocs");
  if (root["gcs_tcs_0"]) f.gcs_tcs[0] = pose(root["gcs_tcs_0"], path, "gcs_tcs_0");
  if (root["gcs_tcs_1"]) f.gcs_tcs[1] = pose(root["gcs_tcs_1"], path, "gcs_tcs_1");
  return f;
}

}  // namespace mca::grasp
