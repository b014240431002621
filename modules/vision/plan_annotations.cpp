// The plan record (blackboard type `grasp_plan`) as a channel of recorders and live views:
// foxglove.ImageAnnotations on the left image, like the overlay of Fig. 5 - the grasp points
// (green when matched in both images, red when not), the grasp regions' edge points V (eq. 14)
// as line strips, the outward normals, the grasp line between the fingers, and a caption.
// Its timestamp is the cycle's, like the image boards' CompressedImage of the same cycle.
// Two views of the same snapshot (BlackboardType::views):
//   /blackboards/plan/right  foxglove.ImageAnnotations on the right image: each left grasp
//                            point's epipolar line L_r = F G_l (eq. 11, F of eq. 6) clipped to
//                            the image, and the matched right points on it;
//   /blackboards/plan/scene  foxglove.SceneUpdate: the triangulated grasp points X_i (spheres,
//                            frame HCS, metres), arrows from the grasp's centre out through
//                            each point (the fingers' approach, reversed), the grasp line.
#include <cmath>
#include <cstring>
#include <vector>
#include <type_traits>

#include "mca/channels.h"
#include "mca/registry.h"
#include "vision/grasp_plan.h"

namespace mca::vision {

namespace {

static_assert(std::is_trivially_copyable_v<GraspPlan>, "a raw snapshot is a memcpy");

struct Rgba {
  double r, g, b, a;
};
const Rgba kGreen{0.1, 0.9, 0.2, 1}, kRed{0.95, 0.15, 0.1, 1}, kYellow{1, 0.85, 0.1, 1}, kCyan{0.1, 0.8, 1, 1},
    kBlue{0.25, 0.45, 1, 1}, kNone{0, 0, 0, 0}, kShade{0, 0, 0, 0.6}, kWhite{1, 1, 1, 1};

void color(std::string& o, const Rgba& c) { append_json_numbers(o, {{"r", c.r}, {"g", c.g}, {"b", c.b}, {"a", c.a}}); }
void point(std::string& o, const cv::Point2d& p) { append_json_numbers(o, {{"x", p.x}, {"y", p.y}}); }

// The caption (`texts`, one entry) in the top left corner, and the end of the message.
void caption_and_end(std::string& o, const std::string& ts, const std::string& text) {
  o += "],\"texts\":[{\"timestamp\":" + ts + ",\"position\":{\"x\":8,\"y\":20},\"text\":";
  append_json_string(o, text);
  o += ",\"font_size\":14,\"text_color\":";
  color(o, kWhite);
  o += ",\"background_color\":";
  color(o, kShade);
  o += ",\"metadata\":[]}]}";
}

// `points` entry: type 1 POINTS, 2 LINE_LOOP, 3 LINE_STRIP, 4 LINE_LIST.
void points_annotation(std::string& o, const std::string& ts, int type, const cv::Point2d* p, int n, const Rgba& c,
                       double thickness) {
  o += "{\"timestamp\":" + ts + ",\"type\":" + std::to_string(type) + ",\"points\":[";
  for (int i = 0; i < n; ++i) {
    if (i) o += ',';
    point(o, p[i]);
  }
  o += "],\"outline_color\":";
  color(o, c);
  o += ",\"outline_colors\":[],\"fill_color\":";
  color(o, kNone);
  o += ",\"thickness\":";
  append_json_number(o, thickness);
  o += ",\"metadata\":[]}";
}

GraspPlan decode(const unsigned char* raw, size_t n) {
  if (n != sizeof(GraspPlan)) throw std::runtime_error("grasp plan snapshot of the wrong size");
  GraspPlan p;
  std::memcpy(static_cast<void*>(&p), raw, sizeof p);
  p.fingers = std::clamp(p.fingers, 0, GraspPlan::kMaxFingers);
  return p;
}

std::string stamp_json(uint64_t stamp) {
  return "{\"sec\":" + std::to_string(stamp / 1000000000ULL) + ",\"nsec\":" + std::to_string(stamp % 1000000000ULL) + "}";
}

void plan_encode(const unsigned char* raw, size_t n, const std::string&, uint64_t stamp, std::string& o) {
  const GraspPlan p = decode(raw, n);
  const int fingers = p.fingers;
  const std::string ts = stamp_json(stamp);
  o += "{\"circles\":[";
  for (int i = 0; i < fingers; ++i) {
    if (i) o += ',';
    o += "{\"timestamp\":" + ts + ",\"position\":";
    point(o, p.finger[i].left);
    o += ",\"diameter\":14,\"thickness\":2,\"fill_color\":";
    color(o, kNone);
    o += ",\"outline_color\":";
    color(o, p.finger[i].accepted ? kGreen : kRed);
    o += ",\"metadata\":[{\"key\":\"finger\",\"value\":\"" + std::to_string(i) + "\"}]}";
  }
  o += "],\"points\":[";
  bool first = true;
  auto sep = [&] {
    if (!first) o += ',';
    first = false;
  };
  for (int i = 0; i < fingers; ++i) {
    const auto& f = p.finger[i];
    const int rn = std::clamp(f.region_points, 0, GraspPlan::kMaxRegionPoints);
    if (rn > 0) {
      sep();
      points_annotation(o, ts, 3, f.region, rn, kYellow, 2);
    }
    const cv::Point2d normal[2] = {f.left, f.left + 30.0 * f.normal};
    sep();
    points_annotation(o, ts, 4, normal, 2, kCyan, 1.5);
  }
  if (fingers >= 2) {
    cv::Point2d line[GraspPlan::kMaxFingers];
    for (int i = 0; i < fingers; ++i) line[i] = p.finger[i].left;
    sep();
    points_annotation(o, ts, fingers == 2 ? 3 : 2, line, fingers, kBlue, 1);
  }
  caption_and_end(o, ts, p.frame == 0 ? std::string("no plan yet")
                                     : "frame " + std::to_string(p.frame) + ": " + std::to_string(p.accepted) + "/" +
                                           std::to_string(fingers) + " grasp points matched" +
                                           (p.ok() ? ", width " + format_param(std::round(p.width * 10000) / 10) + " mm" : ""));
}

// The part of the line a x + b y + c = 0 inside [0, w] x [0, h]; false when it misses.
bool clip_line(const cv::Vec3d& l, double w, double h, cv::Point2d& p0, cv::Point2d& p1) {
  std::vector<cv::Point2d> hits;
  const double a = l[0], b = l[1], c = l[2];
  if (std::abs(b) > 1e-12)
    for (double x : {0.0, w}) {
      const double y = -(a * x + c) / b;
      if (y >= 0 && y <= h) hits.emplace_back(x, y);
    }
  if (std::abs(a) > 1e-12)
    for (double y : {0.0, h}) {
      const double x = -(b * y + c) / a;
      if (x >= 0 && x <= w) hits.emplace_back(x, y);
    }
  if (hits.size() < 2) return false;
  p0 = hits[0];
  p1 = hits[0];
  for (const auto& q : hits)  // the two farthest apart (a corner hit appears twice)
    if (cv::norm(q - p0) > cv::norm(p1 - p0)) p1 = q;
  return cv::norm(p1 - p0) > 0;
}

// The right image's annotations: L_r = F G_l (eq. 11) of each finger's left point, and the
// right points the matcher accepted on them. The image box is that of the calibration's
// principal point (2 c_x by 2 c_y), 640 x 480 without one.
void right_encode(const unsigned char* raw, size_t n, const std::string&, uint64_t stamp, std::string& o) {
  const GraspPlan p = decode(raw, n);
  const std::string ts = stamp_json(stamp);
  const double w = p.K(0, 2) > 0 ? 2 * p.K(0, 2) : 640, h = p.K(1, 2) > 0 ? 2 * p.K(1, 2) : 480;
  const bool has_f = cv::norm(p.F) > 0;
  o += "{\"circles\":[";
  bool first = true;
  for (int i = 0; i < p.fingers; ++i) {
    const auto& f = p.finger[i];
    if (!f.accepted) continue;
    if (!first) o += ',';
    first = false;
    o += "{\"timestamp\":" + ts + ",\"position\":";
    point(o, f.right);
    o += ",\"diameter\":14,\"thickness\":2,\"fill_color\":";
    color(o, kNone);
    o += ",\"outline_color\":";
    color(o, kGreen);
    o += ",\"metadata\":[{\"key\":\"finger\",\"value\":\"" + std::to_string(i) + "\"}]}";
  }
  o += "],\"points\":[";
  first = true;
  for (int i = 0; i < p.fingers && has_f; ++i) {
    const cv::Vec3d l = p.F * cv::Vec3d(p.finger[i].left.x, p.finger[i].left.y, 1.0);  // eq. 11
    cv::Point2d e[2];
    if (!clip_line(l, w, h, e[0], e[1])) continue;
    if (!first) o += ',';
    first = false;
    points_annotation(o, ts, 4, e, 2, p.finger[i].accepted ? kCyan : kRed, 1);
  }
  caption_and_end(o, ts, p.frame == 0 ? std::string("no plan yet")
                                     : has_f ? "frame " + std::to_string(p.frame) + ": epipolar lines of the left grasp points (eq. 11)"
                                             : "frame " + std::to_string(p.frame) + ": no fundamental matrix in the plan");
}

void vec3(std::string& o, const cv::Point3d& v) { append_json_numbers(o, {{"x", v.x}, {"y", v.y}, {"z", v.z}}); }
void pose(std::string& o, const cv::Point3d& at, const cv::Vec4d& q) {
  o += "{\"position\":";
  vec3(o, at);
  o += ",\"orientation\":";
  append_json_numbers(o, {{"x", q[0]}, {"y", q[1]}, {"z", q[2]}, {"w", q[3]}});
  o += '}';
}
// The rotation (x, y, z, w) that turns +x onto the unit vector d.
cv::Vec4d x_to(const cv::Point3d& d) {
  const double w = 1 + d.x;
  if (w < 1e-9) return {0, 0, 1, 0};  // d = -x: half a turn about z
  cv::Vec4d q(0, -d.z, d.y, w);       // cross(x, d), 1 + dot(x, d)
  return q * (1.0 / cv::norm(q));
}

// The 3-D grasp points in the head frame (HCS): one entity "grasp" per plan, replacing the
// previous one (lifetime 0).
void scene_encode(const unsigned char* raw, size_t n, const std::string&, uint64_t stamp, std::string& o) {
  const GraspPlan p = decode(raw, n);
  const std::string ts = stamp_json(stamp);
  cv::Point3d centre(0, 0, 0);
  for (int i = 0; i < p.fingers; ++i) centre += p.finger[i].X;
  if (p.fingers) centre *= 1.0 / p.fingers;
  o += "{\"deletions\":[],\"entities\":[{\"timestamp\":" + ts +
       ",\"frame_id\":\"HCS\",\"id\":\"grasp\",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,"
       "\"metadata\":[{\"key\":\"frame\",\"value\":\"" + std::to_string(p.frame) + "\"}],\"arrows\":[";
  for (int i = 0, k = 0; i < p.fingers; ++i) {
    const cv::Point3d d = p.finger[i].X - centre;
    const double len = cv::norm(d);
    if (!(len > 0)) continue;
    if (k++) o += ',';
    o += "{\"pose\":";
    pose(o, p.finger[i].X, x_to(d * (1.0 / len)));
    o += ",\"shaft_length\":0.03,\"shaft_diameter\":0.003,\"head_length\":0.01,\"head_diameter\":0.008,\"color\":";
    color(o, kCyan);
    o += '}';
  }
  o += "],\"cubes\":[],\"spheres\":[";
  for (int i = 0; i < p.fingers; ++i) {
    if (i) o += ',';
    o += "{\"pose\":";
    pose(o, p.finger[i].X, {0, 0, 0, 1});
    o += ",\"size\":{\"x\":0.012,\"y\":0.012,\"z\":0.012},\"color\":";
    color(o, p.finger[i].accepted ? kGreen : kRed);
    o += '}';
  }
  o += "],\"cylinders\":[],\"lines\":[";
  if (p.fingers >= 2) {
    o += "{\"type\":" + std::string(p.fingers == 2 ? "0" : "1") + ",\"pose\":";
    pose(o, {0, 0, 0}, {0, 0, 0, 1});
    o += ",\"thickness\":2,\"scale_invariant\":true,\"points\":[";
    for (int i = 0; i < p.fingers; ++i) {
      if (i) o += ',';
      vec3(o, p.finger[i].X);
    }
    o += "],\"color\":";
    color(o, kBlue);
    o += ",\"colors\":[],\"indices\":[]}";
  }
  o += "],\"triangles\":[],\"texts\":[],\"models\":[]}]}";
}

std::shared_ptr<const BoardCodec> plan_codec(const char* suffix, const char* schema_name, std::string schema,
                                             void (*encode)(const unsigned char*, size_t, const std::string&, uint64_t,
                                                            std::string&)) {
  auto c = std::make_shared<BoardCodec>();
  c->topic_suffix = suffix;
  c->schema_name = schema_name;
  c->schema_encoding = "jsonschema";
  c->schema = std::move(schema);
  c->snapshot_size = [](const BlackboardBase&) { return sizeof(GraspPlan); };
  c->snapshot = &plain_board_snapshot<GraspPlan>;
  c->encode = encode;
  return c;
}

const detail::BlackboardRegistrar plan_reg(BlackboardType{
    "grasp_plan", "vision::GraspPlan: the plan record the hand uses, one frame as one unit",
    std::type_index(typeid(GraspPlan)), &detail::make_plain_board<GraspPlan>,
    plan_codec("", "foxglove.ImageAnnotations", foxglove_schema("foxglove.ImageAnnotations"), &plan_encode),
    {plan_codec("right", "foxglove.ImageAnnotations", foxglove_schema("foxglove.ImageAnnotations"), &right_encode),
     plan_codec("scene", "foxglove.SceneUpdate", foxglove_schema("foxglove.SceneUpdate"), &scene_encode)}});

}  // namespace

}  // namespace mca::vision
