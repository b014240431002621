// Blackboard type `grasp_frames` (grasp/frame_board.h) and its channels: the board's own
// topic carries WCS->HCS, its views /gcs0, /gcs1 (HCS->GCS_f) and /tcs0, /tcs1 (GCS_f->TCS_f),
// each a foxglove.FrameTransform (fields as Foxglove's published schema).
#include <cstring>
#include <type_traits>

#include "grasp/frame_board.h"
#include "mca/channels.h"
#include "mca/registry.h"

namespace mca::grasp {

namespace {

void transform_json(std::string& o, uint64_t stamp, const char* parent, const char* child, const FramePose& p) {
  o += "{\"timestamp\":{\"sec\":" + std::to_string(stamp / 1000000000ULL) + ",\"nsec\":" + std::to_string(stamp % 1000000000ULL) +
       "},\"parent_frame_id\":\"" + parent + "\",\"child_frame_id\":\"" + child + "\",\"translation\":";
  append_json_numbers(o, {{"x", p.t[0]}, {"y", p.t[1]}, {"z", p.t[2]}});
  o += ",\"rotation\":";
  append_json_numbers(o, {{"x", p.q[0]}, {"y", p.q[1]}, {"z", p.q[2]}, {"w", p.q[3]}});
  o += '}';
}

// Which transform of the set a channel carries.
enum class Which { kHead, kGripper0, kGripper1, kPad0, kPad1 };

template <Which W>
void encode(const unsigned char* raw, size_t n, const std::string&, uint64_t stamp, std::string& o) {
  if (n != sizeof(FrameSet)) throw std::runtime_error("frame set snapshot of the wrong size");
  FrameSet s;
  std::memcpy(static_cast<void*>(&s), raw, sizeof s);
  switch (W) {
    case Which::kHead: return transform_json(o, stamp, "WCS", "HCS", s.wcs_hcs);
    case Which::kGripper0: return transform_json(o, stamp, "HCS", "GCS0", s.hcs_gcs[0]);
    case Which::kGripper1: return transform_json(o, stamp, "HCS", "GCS1", s.hcs_gcs[1]);
    case Which::kPad0: return transform_json(o, stamp, "GCS0", "TCS0", s.gcs_tcs[0]);
    case Which::kPad1: return transform_json(o, stamp, "GCS1", "TCS1", s.gcs_tcs[1]);
  }
}

template <Which W>
std::shared_ptr<const BoardCodec> codec(const char* suffix) {
  auto c = std::make_shared<BoardCodec>();
  c->topic_suffix = suffix;
  c->schema_name = "foxglove.FrameTransform";
  c->schema_encoding = "jsonschema";
  c->schema = foxglove_schema("foxglove.FrameTransform");
  c->snapshot_size = [](const BlackboardBase&) { return sizeof(FrameSet); };
  c->snapshot = &plain_board_snapshot<FrameSet>;
  c->encode = &encode<W>;
  return c;
}

const detail::BlackboardRegistrar frames_reg(BlackboardType{
    "grasp_frames", "grasp::FrameSet: WCS->HCS, HCS->GCS and GCS->TCS of both fingers, as written by grasp.TactileVisualMatcher",
    std::type_index(typeid(FrameSet)), &detail::make_plain_board<FrameSet>, codec<Which::kHead>(""),
    {codec<Which::kGripper0>("gcs0"), codec<Which::kGripper1>("gcs1"), codec<Which::kPad0>("tcs0"), codec<Which::kPad1>("tcs1")}});

}  // namespace

}  // namespace mca::grasp
