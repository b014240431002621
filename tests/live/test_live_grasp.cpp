// The grasp part's own channels through the live server, with the project's client: the right
// image's epipolar lines (foxglove.ImageAnnotations), the 3-D grasp points
// (foxglove.SceneUpdate), the frames WCS->HCS->GCS->TCS (foxglove.FrameTransform) and the
// tactile pads (foxglove.RawImage): schema names and schemas as Foxglove publishes them,
// messages arriving, values that agree with the config and with each other.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>

#include "grasp/frames.h"
#include "live_support.h"
#include "mca/channels.h"
#include "mca/config.h"
#include "mca/registry.h"
#include "vision/grasp_plan.h"
#include "sim/world.h"
#include "support/source_path.h"

using namespace mca;
using namespace mca::test;

namespace {

using Collected = std::map<std::string, std::vector<json>>;

struct GraspLive {
  std::unique_ptr<Part> part;
  std::unique_ptr<LiveServer> server;
  GraspLive() {
    LoadOptions o;
    o.sets = {"hand.heatmap.every_n=0", "vision.overlay.every_n=0"};
    part = load_part(source_path("config/grasp_part.yaml"), o);
    part->use_sim_clock(true);
    LiveConfig cfg = loopback();
    cfg.rate_hz = 1000;
    server = std::make_unique<LiveServer>(*part, cfg);
    part->start();
    server->start();
  }
  ~GraspLive() {
    server->stop();
    part->stop();
  }
};

// Runs the simulated part in steps and collects the messages of `topics` until `done`
// says so or 8 s of part time have passed.
Collected run_and_collect(GraspLive& g, LiveClient& c, const std::vector<std::string>& topics,
                          const std::function<bool(const Collected&)>& done) {
  std::map<uint32_t, std::string> by_sub;
  for (const auto& t : topics) {
    const LiveChannel* ch = c.find(t);
    EXPECT_NE(ch, nullptr) << t;
    if (ch) by_sub[c.subscribe(ch->id)] = t;
  }
  Collected got;
  for (int k = 0; k < 400 && !done(got); ++k) {
    g.part->run_for(milliseconds(20));
    read_until(c, milliseconds(5), [&](const LiveMessage& m) {
      LiveData d;
      if (parse_data(m, d) && by_sub.count(d.subscription)) got[by_sub[d.subscription]].push_back(json::parse(d.payload, nullptr, false));
      return false;
    });
  }
  return got;
}

Eigen::Quaterniond quat(const json& q) { return Eigen::Quaterniond(q["w"].get<double>(), q["x"].get<double>(), q["y"].get<double>(), q["z"].get<double>()); }
Eigen::Vector3d vec(const json& v) { return Eigen::Vector3d(v["x"].get<double>(), v["y"].get<double>(), v["z"].get<double>()); }

}  // namespace

TEST(LiveGrasp, NewChannelsCarryFoxglovesSchemas) {
  GraspLive g;
  LiveClient c(g.server->url());
  const std::map<std::string, std::string> want = {{"/blackboards/plan", "foxglove.ImageAnnotations"},
                                                   {"/blackboards/plan/right", "foxglove.ImageAnnotations"},
                                                   {"/blackboards/plan/scene", "foxglove.SceneUpdate"},
                                                   {"/blackboards/frames", "foxglove.FrameTransform"},
                                                   {"/blackboards/frames/gcs0", "foxglove.FrameTransform"},
                                                   {"/blackboards/frames/gcs1", "foxglove.FrameTransform"},
                                                   {"/blackboards/frames/tcs0", "foxglove.FrameTransform"},
                                                   {"/blackboards/frames/tcs1", "foxglove.FrameTransform"},
                                                   {"/blackboards/pads", "foxglove.RawImage"}};
  for (const auto& [topic, schema] : want) {
    const LiveChannel* ch = c.find(topic);
    ASSERT_NE(ch, nullptr) << topic;
    EXPECT_EQ(ch->schema_name, schema) << topic;
    EXPECT_EQ(ch->schema_encoding, "jsonschema") << topic;
    EXPECT_EQ(ch->encoding, "json") << topic;
    json s = json::parse(ch->schema, nullptr, false);
    ASSERT_TRUE(s.is_object()) << topic;
    EXPECT_EQ(s["title"], schema) << topic;
    if (schema != "foxglove.ImageAnnotations") {
      EXPECT_EQ(s, json::parse(foxglove_schema(schema))) << topic;
    }
  }
  json fs = json::parse(foxglove_schema("foxglove.FrameTransform"));
  EXPECT_EQ(fs["required"], json::array({"timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"}));
  json raw = json::parse(foxglove_schema("foxglove.RawImage"));
  EXPECT_EQ(raw["required"], json::array({"timestamp", "frame_id", "width", "height", "encoding", "step", "data"}));
  EXPECT_THROW(foxglove_schema("foxglove.Nothing"), std::invalid_argument);
}

TEST(LiveGrasp, EpipolarLinesPassThroughTheMatchedRightPoints) {
  GraspLive g;
  LiveClient c(g.server->url());
  auto got = run_and_collect(g, c, {"/blackboards/plan/right"}, [](const Collected& m) {
    auto it = m.find("/blackboards/plan/right");
    if (it == m.end()) return false;
    for (const json& a : it->second) if (a["circles"].size() >= 2) return true;
    return false;
  });
  ASSERT_FALSE(got["/blackboards/plan/right"].empty());
  const json* a = nullptr;
  for (const json& x : got["/blackboards/plan/right"]) if (x["circles"].size() >= 2) a = &x;
  ASSERT_NE(a, nullptr) << "no plan with two matched right points";
  ASSERT_EQ((*a)["points"].size(), 2u) << a->dump();
  for (const json& circle : (*a)["circles"]) {
    const int f = std::stoi(circle["metadata"][0]["value"].get<std::string>());
    const json& line = (*a)["points"][size_t(f)];
    EXPECT_EQ(line["type"], 4);  // LINE_LIST: one segment across the image
    const Eigen::Vector2d p(circle["position"]["x"].get<double>(), circle["position"]["y"].get<double>());
    const Eigen::Vector2d e0(line["points"][0]["x"].get<double>(), line["points"][0]["y"].get<double>());
    const Eigen::Vector2d e1(line["points"][1]["x"].get<double>(), line["points"][1]["y"].get<double>());
    const Eigen::Vector2d d = (e1 - e0).normalized();
    const double dist = std::abs((p - e0).x() * d.y() - (p - e0).y() * d.x());
    // the matcher accepts a right point within max_deviation_px (2 px) of L_r (eq. 12)
    EXPECT_LT(dist, 2.5) << "finger " << f << ": the right point is " << dist << " px off its epipolar line";
    EXPECT_GT((e1 - e0).norm(), 300) << "the line crosses the 640 px image";
  }
}

TEST(LiveGrasp, SceneHasASpherePerGraspPointInTheHeadFrame) {
  GraspLive g;
  LiveClient c(g.server->url());
  auto got = run_and_collect(g, c, {"/blackboards/plan/scene", "/hand/matcher/so"}, [](const Collected& m) {
    auto it = m.find("/blackboards/plan/scene");
    return it != m.end() && !it->second.empty() && it->second.back()["entities"][0]["spheres"].size() >= 2 && m.count("/hand/matcher/so") &&
           m.at("/hand/matcher/so").back()["plan_frame"].get<double>() > 0;
  });
  ASSERT_FALSE(got["/blackboards/plan/scene"].empty());
  const json& s = got["/blackboards/plan/scene"].back();
  ASSERT_EQ(s["entities"].size(), 1u);
  const json& e = s["entities"][0];
  EXPECT_EQ(e["frame_id"], "HCS");
  for (const char* k : {"timestamp", "frame_id", "id", "lifetime", "frame_locked", "metadata", "arrows", "cubes", "spheres",
                        "cylinders", "lines", "triangles", "texts", "models"})
    EXPECT_TRUE(e.contains(k)) << k;
  ASSERT_EQ(e["spheres"].size(), 2u) << "the planner's two fingers";
  EXPECT_EQ(e["arrows"].size(), 2u);
  EXPECT_EQ(e["lines"].size(), 1u);
  const Eigen::Vector3d x0 = vec(e["spheres"][0]["pose"]["position"]), x1 = vec(e["spheres"][1]["pose"]["position"]);
  EXPECT_GT(x0.z(), 0.1);  // in front of the left camera
  EXPECT_LT(x0.z(), 3.0);
  EXPECT_GT((x1 - x0).norm(), 0.005);
  EXPECT_LT((x1 - x0).norm(), 0.3);
  // an arrow starts at its sphere and points away from the other finger
  const Eigen::Vector3d dir = quat(e["arrows"][0]["pose"]["orientation"]) * Eigen::Vector3d::UnitX();
  EXPECT_LT((vec(e["arrows"][0]["pose"]["position"]) - x0).norm(), 1e-9);
  EXPECT_GT(dir.dot((x0 - x1).normalized()), 0.99);
}

TEST(LiveGrasp, FrameTransformsAgreeWithTheSceneAndTheFramesFile) {
  GraspLive g;
  LiveClient c(g.server->url());
  const std::vector<std::string> topics = {"/blackboards/frames", "/blackboards/frames/tcs0", "/blackboards/frames/tcs1",
                                           "/blackboards/frames/gcs0", "/hand/matcher/so"};
  auto got = run_and_collect(g, c, topics, [&](const Collected& m) {
    for (const auto& t : topics)
      if (!m.count(t)) return false;
    return m.at("/hand/matcher/so").back()["plan_frame"].get<double>() > 0 &&
           m.at("/blackboards/frames/gcs0").back()["translation"]["z"].get<double>() != 0;
  });
  for (const auto& t : topics) ASSERT_FALSE(got[t].empty()) << t;
  // WCS->HCS: the head pose of the scene (the world blackboard)
  auto w = static_cast<Blackboard<sim::World>&>(*g.part->blackboards().at("world")).read();
  ASSERT_TRUE(w && w->scene);
  const cv::Matx33d R = w->scene->table_to_head_rotation();
  const cv::Vec3d t = w->scene->table_to_head_translation();
  Eigen::Matrix3d Rh;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) Rh(r, k) = R(k, r);
  const Eigen::Vector3d head = -Rh * Eigen::Vector3d(t[0], t[1], t[2]);
  const json& h = got["/blackboards/frames"].back();
  EXPECT_EQ(h["parent_frame_id"], "WCS");
  EXPECT_EQ(h["child_frame_id"], "HCS");
  EXPECT_LT((vec(h["translation"]) - head).norm(), 1e-9);
  EXPECT_LT((quat(h["rotation"]).toRotationMatrix() - Rh).norm(), 1e-9);
  // GCS->TCS: the frames file
  const grasp::Frames frames = grasp::Frames::load(source_path("config/frames/grasp_frames.yaml"));
  for (int f = 0; f < 2; ++f) {
    const json& p = got[f ? "/blackboards/frames/tcs1" : "/blackboards/frames/tcs0"].back();
    EXPECT_EQ(p["parent_frame_id"], f ? "GCS1" : "GCS0");
    EXPECT_EQ(p["child_frame_id"], f ? "TCS1" : "TCS0");
    EXPECT_LT((vec(p["translation"]) - frames.gcs_tcs[f].translation()).norm(), 1e-12);
    EXPECT_LT((quat(p["rotation"]).toRotationMatrix() - frames.gcs_tcs[f].linear()).norm(), 1e-9);
  }
  // HCS->GCS0: at the latched plan's grasp point of finger 0
  const json& gc = got["/blackboards/frames/gcs0"].back();
  const json& so = got["/hand/matcher/so"].back();
  EXPECT_EQ(gc["parent_frame_id"], "HCS");
  EXPECT_NEAR(gc["translation"]["x"].get<double>(), so["X0"].get<double>(), 0.05);
  EXPECT_NEAR(gc["translation"]["z"].get<double>(), so["Z0"].get<double>(), 0.05);
}

TEST(LiveGrasp, TactilePadsAreARawImageThatShowsTheContact) {
  GraspLive g;
  LiveClient c(g.server->url());
  int brightest = 0;
  auto got = run_and_collect(g, c, {"/blackboards/pads"}, [&](const Collected& m) {
    auto it = m.find("/blackboards/pads");
    if (it == m.end()) return false;
    std::string px;
    if (base64_decode(it->second.back()["data"].get<std::string>(), px))
      for (unsigned char v : px) brightest = std::max(brightest, int(v));
    return brightest > 0;
  });
  ASSERT_FALSE(got["/blackboards/pads"].empty());
  const json& img = got["/blackboards/pads"].back();
  EXPECT_EQ(img["encoding"], "mono8");
  EXPECT_EQ(img["width"], 2 * 8 * 8 + 4);  // two pads of 8 columns, 8 px a cell, 4 px apart
  EXPECT_EQ(img["height"], 7 * 8);
  EXPECT_EQ(img["step"], img["width"]);
  EXPECT_EQ(img["frame_id"], "pads");
  std::string px;
  ASSERT_TRUE(base64_decode(img["data"].get<std::string>(), px));
  EXPECT_EQ(px.size(), size_t(img["width"].get<int>() * img["height"].get<int>()));
  EXPECT_GT(brightest, 0) << "no contact on the pads in 8 s of the simulated grasp";
}

// The right view's line is L_r = F G_l (eq. 11), not F^T G_l: with a general F the two differ.
TEST(LiveGrasp, RightViewDrawsFTimesTheLeftPointClippedToTheImage) {
  const BlackboardType* t = Registry::instance().find_blackboard("grasp_plan");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->views.size(), 2u);
  const BoardCodec& right = *t->views[0];
  EXPECT_EQ(right.topic_suffix, "right");
  auto board = make_board("grasp_plan", "plan");
  auto& b = typed_board<vision::GraspPlan>(board);
  vision::GraspPlan& p = b.begin_write();
  p.frame = 3;
  p.fingers = 1;
  p.K = cv::Matx33d(500, 0, 320, 0, 500, 240, 0, 0, 1);
  p.F = cv::Matx33d(0, -1e-6, 2e-4, 3e-6, 0, -0.02, -1e-3, 0.021, 0.1);
  p.finger[0].left = {200, 150};
  p.finger[0].accepted = true;
  p.finger[0].right = {180, 151};
  b.commit(TimePoint(1));
  std::vector<unsigned char> raw(right.snapshot_size(*board));
  ASSERT_EQ(right.snapshot(*board, raw.data(), raw.size()), raw.size());
  std::string out;
  right.encode(raw.data(), raw.size(), "plan", 5, out);
  json a = json::parse(out);
  ASSERT_EQ(a["points"].size(), 1u);
  const cv::Vec3d l = p.F * cv::Vec3d(200, 150, 1), lt = p.F.t() * cv::Vec3d(200, 150, 1);
  for (const json& e : a["points"][0]["points"]) {
    const double x = e["x"].get<double>(), y = e["y"].get<double>();
    EXPECT_NEAR((l[0] * x + l[1] * y + l[2]) / std::hypot(l[0], l[1]), 0.0, 1e-6);
    EXPECT_GT(std::abs((lt[0] * x + lt[1] * y + lt[2]) / std::hypot(lt[0], lt[1])), 1.0) << "drawn F^T G_l";
    EXPECT_TRUE(std::abs(x) < 1e-6 || std::abs(x - 640) < 1e-6 || std::abs(y) < 1e-6 || std::abs(y - 480) < 1e-6) << x << "," << y;
  }
  EXPECT_EQ(a["circles"].size(), 1u);
  EXPECT_EQ(a["circles"][0]["position"], json({{"x", 180}, {"y", 151}}));
}
