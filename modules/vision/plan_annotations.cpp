// The plan record (blackboard type `grasp_plan`) as a channel of recorders and live views:
// foxglove.ImageAnnotations on the left image, like the overlay of Fig. 5 - the grasp points
// (green when matched in both images, red when not), the grasp regions' edge points V (eq. 14)
// as line strips, the outward normals, the grasp line between the fingers, and a caption.
// Its timestamp is the cycle's, like the image boards' CompressedImage of the same cycle.
#include <cstring>
#include <type_traits>

#include "mca/channels.h"
#include "mca/registry.h"
#include "vision/grasp_plan.h"

namespace mca::vision {

namespace {

static_assert(std::is_trivially_copyable_v<GraspPlan>, "a raw snapshot is a memcpy");

// The JSON schema, with the fields (and required lists) of Foxglove's published
// foxglove.ImageAnnotations schema.
std::string annotations_schema() {
  const std::string time =
      R"({"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"description":"Timestamp of annotation"})";
  auto color = [](const char* what) {
    return std::string(R"({"title":"foxglove.Color","description":")") + what +
           R"(","type":"object","properties":{"r":{"type":"number","description":"Red value between 0 and 1"},"g":{"type":"number","description":"Green value between 0 and 1"},"b":{"type":"number","description":"Blue value between 0 and 1"},"a":{"type":"number","description":"Alpha value between 0 and 1"}},"required":["r","g","b","a"]})";
  };
  auto point2 = [](const char* what) {
    return std::string(R"({"title":"foxglove.Point2","description":")") + what +
           R"(","type":"object","properties":{"x":{"type":"number","description":"x coordinate position"},"y":{"type":"number","description":"y coordinate position"}},"required":["x","y"]})";
  };
  const std::string metadata =
      R"({"type":"array","items":{"title":"foxglove.KeyValuePair","description":"A key with its associated value","type":"object","properties":{"key":{"type":"string","description":"Key"},"value":{"type":"string","description":"Value"}},"required":["key","value"]},"description":"Additional user-provided metadata associated with the annotation. Keys must be unique."})";
  const std::string circle =
      R"({"title":"foxglove.CircleAnnotation","description":"A circle annotation on a 2D image","type":"object","properties":{"timestamp":)" +
      time + R"(,"position":)" + point2("Center of the circle in 2D image coordinates (pixels).") +
      R"(,"diameter":{"type":"number","description":"Circle diameter in pixels"},"thickness":{"type":"number","description":"Line thickness in pixels"},"fill_color":)" +
      color("Fill color") + R"(,"outline_color":)" + color("Outline color") + R"(,"metadata":)" + metadata +
      R"(},"required":["timestamp","position","diameter","thickness","fill_color","outline_color","metadata"]})";
  const std::string points =
      R"({"title":"foxglove.PointsAnnotation","description":"An array of points on a 2D image","type":"object","properties":{"timestamp":)" +
      time +
      R"(,"type":{"title":"foxglove.PointsAnnotationType","description":"Type of points annotation to draw","oneOf":[{"title":"UNKNOWN","const":0},{"title":"POINTS","const":1},{"title":"LINE_LOOP","const":2},{"title":"LINE_STRIP","const":3},{"title":"LINE_LIST","const":4}]},"points":{"type":"array","items":)" +
      point2("A point representing a position in 2D space") +
      R"(,"description":"Points in 2D image coordinates (pixels)."},"outline_color":)" + color("Outline color") +
      R"(,"outline_colors":{"type":"array","items":)" + color("A color in RGBA format") +
      R"(,"description":"Per-point colors, if `type` is `POINTS`, or per-segment stroke colors, if `type` is `LINE_LIST`, `LINE_STRIP` or `LINE_LOOP`."},"fill_color":)" +
      color("Fill color") + R"(,"thickness":{"type":"number","description":"Stroke thickness in pixels"},"metadata":)" + metadata +
      R"(},"required":["timestamp","type","points","outline_color","outline_colors","fill_color","thickness","metadata"]})";
  const std::string text =
      R"({"title":"foxglove.TextAnnotation","description":"A text label on a 2D image","type":"object","properties":{"timestamp":)" +
      time + R"(,"position":)" + point2("Bottom-left origin of the text label in 2D image coordinates (pixels).") +
      R"(,"text":{"type":"string","description":"Text to display"},"font_size":{"type":"number","description":"Font size in pixels"},"text_color":)" +
      color("Text color") + R"(,"background_color":)" + color("Background fill color") + R"(,"metadata":)" + metadata +
      R"(},"required":["timestamp","position","text","font_size","text_color","background_color","metadata"]})";
  return R"({"title":"foxglove.ImageAnnotations","description":"Array of annotations for a 2D image","type":"object","properties":{"circles":{"type":"array","items":)" +
         circle + R"(,"description":"Circle annotations"},"points":{"type":"array","items":)" + points +
         R"(,"description":"Points annotations"},"texts":{"type":"array","items":)" + text +
         R"(,"description":"Text annotations"}},"required":["circles","points","texts"]})";
}

struct Rgba {
  double r, g, b, a;
};
const Rgba kGreen{0.1, 0.9, 0.2, 1}, kRed{0.95, 0.15, 0.1, 1}, kYellow{1, 0.85, 0.1, 1}, kCyan{0.1, 0.8, 1, 1},
    kBlue{0.25, 0.45, 1, 1}, kNone{0, 0, 0, 0}, kShade{0, 0, 0, 0.6}, kWhite{1, 1, 1, 1};

void color(std::string& o, const Rgba& c) {
  o += "{\"r\":";
  append_json_number(o, c.r);
  o += ",\"g\":";
  append_json_number(o, c.g);
  o += ",\"b\":";
  append_json_number(o, c.b);
  o += ",\"a\":";
  append_json_number(o, c.a);
  o += '}';
}
void point(std::string& o, const cv::Point2d& p) {
  o += "{\"x\":";
  append_json_number(o, p.x);
  o += ",\"y\":";
  append_json_number(o, p.y);
  o += '}';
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

void plan_encode(const unsigned char* raw, size_t n, const std::string&, uint64_t stamp, std::string& o) {
  if (n != sizeof(GraspPlan)) throw std::runtime_error("grasp plan snapshot of the wrong size");
  GraspPlan p;
  std::memcpy(static_cast<void*>(&p), raw, sizeof p);
  const int fingers = std::clamp(p.fingers, 0, GraspPlan::kMaxFingers);
  const std::string ts = "{\"sec\":" + std::to_string(stamp / 1000000000ULL) + ",\"nsec\":" + std::to_string(stamp % 1000000000ULL) + "}";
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
  o += "],\"texts\":[{\"timestamp\":" + ts + ",\"position\":{\"x\":8,\"y\":20},\"text\":";
  std::string caption = p.frame == 0 ? std::string("no plan yet")
                                     : "frame " + std::to_string(p.frame) + ": " + std::to_string(p.accepted) + "/" +
                                           std::to_string(fingers) + " grasp points matched" +
                                           (p.ok() ? ", width " + format_param(std::round(p.width * 10000) / 10) + " mm" : "");
  append_json_string(o, caption);
  o += ",\"font_size\":14,\"text_color\":";
  color(o, kWhite);
  o += ",\"background_color\":";
  color(o, kShade);
  o += ",\"metadata\":[]}]}";
}

std::shared_ptr<const BoardCodec> plan_codec() {
  auto c = std::make_shared<BoardCodec>();
  c->schema_name = "foxglove.ImageAnnotations";
  c->schema_encoding = "jsonschema";
  c->schema = annotations_schema();
  c->snapshot_size = [](const BlackboardBase&) { return sizeof(GraspPlan); };
  c->snapshot = [](const BlackboardBase& b, unsigned char* out, size_t cap) -> size_t {
    if (cap < sizeof(GraspPlan)) return 0;
    auto r = static_cast<const Blackboard<GraspPlan>&>(b).read();
    if (!r) return 0;
    std::memcpy(out, static_cast<const void*>(&*r), sizeof(GraspPlan));
    return sizeof(GraspPlan);
  };
  c->encode = &plan_encode;
  return c;
}

const detail::BlackboardRegistrar plan_reg(BlackboardType{
    "grasp_plan", "vision::GraspPlan: the plan record the hand uses, one frame as one unit",
    std::type_index(typeid(GraspPlan)), &detail::make_plain_board<GraspPlan>, plan_codec()});

}  // namespace

}  // namespace mca::vision
