// Reading a scene file into a SceneSpec (stereo_scene.h): every number finite and in a sane
// range, every size bounded, every error a ConfigError at file:line:column.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "mca/error.h"
#include "sim/stereo_scene.h"
#include "vision/input_limits.h"

namespace mca::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The nodes of one scene file, read with their file:line context.
class SceneReader {
 public:
  explicit SceneReader(std::string path) : path_(std::move(path)) {}

  YAML::Node root() const {
    // a FIFO or device would block the YAML reader, a huge file would be read whole
    if (Status file = vision::check_input_file(path_, vision::limits::kMaxTextFileBytes, "scene file"); !file) {
      const std::string& why = file.message();
      if (why.find("does not exist") != std::string::npos) throw ConfigError(SourceLocation{path_, 0, 0}, "cannot read scene file (it does not exist)");
      throw ConfigError(SourceLocation{path_, 0, 0}, "cannot read scene file: " + why);
    }
    try {
      return YAML::LoadFile(path_);
    } catch (const YAML::BadFile&) {
      throw ConfigError(SourceLocation{path_, 0, 0}, "cannot read scene file");
    } catch (const YAML::ParserException& e) {
      throw ConfigError(SourceLocation{path_, e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
    }
  }
  SourceLocation at(const YAML::Node& n) const { return SourceLocation{path_, n.Mark().line + 1, n.Mark().column + 1}; }
  SourceLocation top() const { return SourceLocation{path_, 1, 1}; }
  // every number finite and in a sane range: NaN or 1e300 would give NaN rays or endless renders
  double num(const YAML::Node& n, const char* what, double lo = -1e6, double hi = 1e6) const {
    double v;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(at(n), std::string(what) + " expects a number");
    }
    Status in_range = vision::check_number(v, lo, hi);
    if (!in_range) throw ConfigError(at(n), std::string(what) + " " + in_range.message());
    return v;
  }
  void get(const YAML::Node& m, const char* key, double& out, double lo = -1e6, double hi = 1e6) const {
    if (m[key]) out = num(m[key], key, lo, hi);
  }

  void head(const YAML::Node& h, HeadSpec& head) const {
    if (!h.IsMap()) throw ConfigError(at(h), "'head' is a mapping like {width: 640, height: 480, focal_mm: 4.8, ...}");
    double w = head.size.width, ht = head.size.height;
    get(h, "width", w, 16, SceneSpec::kMaxSide);
    get(h, "height", ht, 16, SceneSpec::kMaxSide);
    if (w != std::floor(w) || ht != std::floor(ht)) throw ConfigError(at(h), "head width and height are whole pixels");
    head.size = cv::Size(int(w), int(ht));
    get(h, "focal_mm", head.focal_mm, 1e-3, 1e3);
    get(h, "pixel_um", head.pixel_um, 1e-3, 1e3);
    get(h, "baseline_m", head.baseline_m, 1e-4, 10);
    get(h, "vergence_deg", head.vergence_deg, -45, 45);
    get(h, "distance_m", head.distance_m, 1e-3, 100);
    get(h, "elevation_deg", head.elevation_deg, 1, 90);
    const double f = head.focal_mm * 1e3 / head.pixel_um;
    if (f < 1 || f > 1e6) throw ConfigError(at(h), "focal_mm / pixel_um gives a focal length of " + std::to_string(f) + " px, outside [1, 1e6]");
    if (YAML::Node d = h["distortion"]) {
      if (!d.IsSequence() || d.size() != 5) throw ConfigError(at(d), "distortion expects [k1, k2, p1, p2, k3]");
      head.distortion = cv::Mat(1, 5, CV_64F);
      for (int i = 0; i < 5; ++i) head.distortion.at<double>(i) = num(d[i], "distortion", -1e3, 1e3);
    }
  }

  SceneObject object(const YAML::Node& o) const {
    SceneObject ob;
    if (!o.IsMap()) throw ConfigError(at(o), "an object is a mapping like {polygon: [[x, y], ...], height: ...}");
    YAML::Node poly = o["polygon"];
    if (!poly || !poly.IsSequence() || poly.size() < 3) throw ConfigError(at(o), "an object needs a 'polygon' of at least 3 [x, y] points (m)");
    if (poly.size() > SceneSpec::kMaxPolygonPoints)
      throw ConfigError(at(poly), "a polygon has at most " + std::to_string(SceneSpec::kMaxPolygonPoints) + " points, got " + std::to_string(poly.size()));
    for (const auto& p : poly) {
      if (!p.IsSequence() || p.size() != 2) throw ConfigError(at(p), "a polygon point is [x, y]");
      ob.polygon.emplace_back(num(p[0], "polygon", -100, 100), num(p[1], "polygon", -100, 100));
    }
    get(o, "height", ob.height, -100, 100);
    get(o, "x", ob.x, -100, 100);
    get(o, "y", ob.y, -100, 100);
    double yaw_deg = 0;
    get(o, "yaw_deg", yaw_deg, -3600, 3600);
    ob.yaw = yaw_deg * kPi / 180.0;
    get(o, "albedo", ob.albedo, 0, 10);
    get(o, "texture", ob.texture, 0, 10);
    if (ob.height <= 0) throw ConfigError(at(o), "object height must be > 0");
    return ob;
  }

 private:
  std::string path_;
};

}  // namespace

Status SceneSpec::check_size(cv::Size size, int supersampling) {
  const std::string text = std::to_string(size.width) + "x" + std::to_string(size.height);
  if (size.width < 16 || size.height < 16 || size.width > kMaxSide || size.height > kMaxSide)
    return Status::error("head size " + text + " must be at least 16x16 and at most " + std::to_string(kMaxSide) +
                         " px a side");
  if (supersampling < 1 || supersampling > 8)
    return Status::error("supersampling must be in 1..8, got " + std::to_string(supersampling));
  if (double(size.width) * size.height * supersampling * supersampling > kMaxRays)
    return Status::error("head size " + text + " with supersampling " + std::to_string(supersampling) +
                         " needs more than " + std::to_string(int(kMaxRays / 1e6)) + " M rays per image; lower one of them");
  return {};
}

SceneSpec SceneSpec::load(const std::string& path) {
  SceneSpec s;
  const SceneReader in(path);
  const YAML::Node root = in.root();
  if (!root.IsMap()) throw ConfigError(in.top(), "a scene file is a mapping with 'objects:'");
  if (YAML::Node h = root["head"]) in.head(h, s.head);
  in.get(root, "table_albedo", s.table_albedo, 0, 10);
  in.get(root, "table_texture", s.table_texture, 0, 10);
  in.get(root, "table_stripes", s.table_stripes, 0, 1);
  in.get(root, "stripe_period_m", s.stripe_period_m, 1e-4, 100);
  in.get(root, "ambient", s.ambient, 0, 1);
  in.get(root, "noise_sigma", s.noise_sigma, 0, 255);
  in.get(root, "blur_px", s.blur_px, 0, 20);
  double ss = s.supersampling;
  in.get(root, "supersampling", ss, 1, 8);
  s.supersampling = int(ss);
  if (YAML::Node l = root["light"]) {
    if (!l.IsSequence() || l.size() != 3) throw ConfigError(in.at(l), "light expects [x, y, z]");
    s.light = cv::Vec3d(in.num(l[0], "light"), in.num(l[1], "light"), in.num(l[2], "light"));
    if (cv::norm(s.light) < 1e-9) throw ConfigError(in.at(l), "light must not be [0, 0, 0]");
  }
  YAML::Node objs = root["objects"];
  if (!objs || !objs.IsSequence() || objs.size() == 0)
    throw ConfigError(in.top(), "a scene needs 'objects:', a list of {polygon: [[x, y], ...], height: ...}");
  if (objs.size() > kMaxObjects)
    throw ConfigError(in.at(objs), "a scene holds at most " + std::to_string(kMaxObjects) + " objects, got " + std::to_string(objs.size()));
  for (const auto& o : objs) s.objects.push_back(in.object(o));
  if (Status size = check_size(s.head.size, s.supersampling); !size) throw ConfigError(in.top(), size.message());
  return s;
}

}  // namespace mca::sim
