// The live server (mca/live_server.h) with the project's own client (mca/live_client.h, the
// code of `mca live`), in process, on loopback: handshake, serverInfo, advertise, subscribe,
// rate limit, time, parameters, client publishing, limits.
#include <gtest/gtest.h>

#include "support/status_assert.h"

#include <cstring>
#include <filesystem>
#include <sched.h>
#include <opencv2/core.hpp>
#include <sstream>
#include <thread>

#include "live_support.h"
#include "mca/blackboard.h"
#include "mca/channels.h"
#include "mca/registry.h"
#include "vision/grasp_plan.h"

using namespace mca;
using namespace mca::test;
using Clock = std::chrono::steady_clock;

namespace {

// Noise (PNG cannot shrink it): the images are as large as they get.
class Camera : public Module {
 public:
  BlackboardWriter<cv::Mat> out{this, "img"};
  void sense() override {
    cv::Mat& m = out.begin_write();
    uint32_t x = uint32_t(cycle()) * 2654435761u + 1;
    for (size_t i = 0; i < m.total() * m.elemSize(); ++i) {
      x ^= x << 13, x ^= x >> 17, x ^= x << 5;
      m.data[i] = uint8_t(x);
    }
    out.commit();
  }
};

std::unique_ptr<Part> camera_part(int w = 64, int h = 48) {
  auto p = std::make_unique<Part>("cam");
  p->add_loop("cam", LoopConfig{milliseconds(20)});
  p->add_group("g", "cam").add<Camera>("cam");
  BlackboardOptions bo;
  bo.values = {{"type", "image"}, {"width", std::to_string(w)}, {"height", std::to_string(h)}};
  p->add_blackboard(Registry::instance().find_blackboard("image")->make("img", bo));
  p->build();
  return p;
}

}  // namespace

TEST(Live, HandshakePrefersSdkAndEchoesTheChosenSubprotocol) {
  Running r;
  LiveClient both(r.url(), milliseconds(5000), {"foxglove.websocket.v1", "foxglove.sdk.v1"});
  EXPECT_EQ(both.subprotocol(), "foxglove.sdk.v1");
  LiveClient old(r.url(), milliseconds(5000), {"foxglove.websocket.v1"});
  EXPECT_EQ(old.subprotocol(), "foxglove.websocket.v1");
  try {
    LiveClient none(r.url(), milliseconds(5000), {"chat"});
    FAIL() << "a client without a Foxglove subprotocol was accepted";
  } catch (const LiveError& e) {
    EXPECT_NE(std::string(e.what()).find("HTTP 400"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("foxglove.sdk.v1"), std::string::npos) << e.what();
  }
}

TEST(Live, ServerInfoAndAdvertiseDescribeEveryChannel) {
  Running r;
  LiveClient c(r.url());
  const json info = json::parse(c.server_info().message);
  EXPECT_EQ(info["name"], "probe");
  EXPECT_EQ(info["capabilities"], json::array({"parameters", "parametersSubscribe", "time"}));  // no clientPublish: writes off
  EXPECT_EQ(info["supportedEncodings"], json::array({"json"}));
  EXPECT_TRUE(info["sessionId"].is_string());
  EXPECT_EQ(c.server_info().name, "probe");
  EXPECT_EQ(c.server_info().capabilities, (std::vector<std::string>{"parameters", "parametersSubscribe", "time"}));
  EXPECT_FALSE(c.server_info().has("clientPublish"));
  EXPECT_EQ(c.server_info().session_id, info["sessionId"].get<std::string>());
  auto all = part_channels(*r.part);
  ASSERT_EQ(c.channels().size(), all.size() + 1);  // and the statistics
  EXPECT_EQ(c.channels().back().topic, "/mcakit/stats");
  EXPECT_EQ(c.channels().back().schema_name, "mcakit.Stats");
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(c.channels()[i].id, all[i].id);
    EXPECT_EQ(c.channels()[i].topic, all[i].topic);
    EXPECT_EQ(c.channels()[i].encoding, "json");
    EXPECT_EQ(c.channels()[i].schema_encoding, "jsonschema");
    EXPECT_EQ(c.channels()[i].schema, all[i].schema);
  }
  const LiveChannel* so = c.find("/g/m/so");
  ASSERT_NE(so, nullptr);
  json schema = json::parse(so->schema);
  EXPECT_EQ(schema["properties"]["value"]["type"], "number");
  EXPECT_NE(schema["properties"]["value"]["description"].get<std::string>().find("mm"), std::string::npos);
  Running w(loopback(true));
  LiveClient cw(w.url());
  EXPECT_EQ(json::parse(cw.server_info().message)["capabilities"],
            json::array({"parameters", "parametersSubscribe", "time", "clientPublish"}));
  EXPECT_TRUE(cw.server_info().has("clientPublish"));
}

TEST(Live, TimeMessagesAdvance) {
  Running r;
  LiveClient c(r.url());
  std::vector<uint64_t> times;
  read_until(c, milliseconds(2000), [&](const LiveMessage& m) {
    uint64_t t;
    if (parse_time(m, t)) times.push_back(t);
    return times.size() >= 3;
  });
  ASSERT_GE(times.size(), 3u);
  EXPECT_GT(times[2], times[0]);
}

TEST(Live, ImageBoardIsACompressedImage) {
  Running r(loopback(), camera_part());
  LiveClient c(r.url());
  const LiveChannel* ch = c.find("/blackboards/img");
  ASSERT_NE(ch, nullptr);
  EXPECT_EQ(ch->schema_name, "foxglove.CompressedImage");
  uint32_t sub = c.subscribe(ch->id);
  std::vector<std::pair<uint64_t, json>> got;
  read_until(c, scaled(milliseconds(20000)), [&](const LiveMessage& m) {
    LiveData x;
    if (parse_data(m, x) && x.subscription == sub) got.emplace_back(x.timestamp_ns, json::parse(x.payload, nullptr, false));
    return got.size() >= 2;
  });
  ASSERT_GE(got.size(), 2u);
  const json& img = got.back().second;
  EXPECT_EQ(img["format"], "png");
  EXPECT_EQ(img["frame_id"], "img");
  std::string png;
  ASSERT_TRUE(base64_decode(img["data"].get<std::string>(), png));
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

TEST(Live, GetParametersListsEveryParameterWithItsValue) {
  Running r;
  LiveClient c(r.url());
  std::vector<LiveParameter> ps = c.get_parameters({});
  std::map<std::string, LiveParameter> by;
  for (const auto& p : ps) by[p.name] = p;
  ASSERT_EQ(by.size(), 5u);
  EXPECT_EQ(by["g.m.gain"].value, LiveValue(1.0));
  EXPECT_EQ(by["g.m.gain"].type, "float64");
  EXPECT_EQ(by["g.m.count"].value, LiveValue(3));
  EXPECT_EQ(by["g.m.count"].type, "");
  EXPECT_EQ(by["g.m.flag"].value, LiveValue(false));
  EXPECT_EQ(by["g.m.label"].value, LiveValue("probe"));
  EXPECT_EQ(by["g.m.size"].value, LiveValue(4));
  std::vector<LiveParameter> one = c.get_parameters({"g.m.count"});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].name, "g.m.count");
}

TEST(Live, SetRuntimeParameterChangesBehaviourAndIsBroadcast) {
  Running r(loopback(true));
  ASSERT_TRUE(mca::test::is_ok(r.part->set_value("g.m.si.x", 2.0)));
  LiveClient watcher(r.url());
  watcher.send_text(R"({"op":"subscribeParameterUpdates","parameterNames":["g.m.gain"]})");
  LiveClient c(r.url());
  EXPECT_TRUE(mca::test::is_ok(c.set_parameter("g.m.gain", 3.5)));
  json update;
  ASSERT_TRUE(read_until(watcher, milliseconds(3000), [&](const LiveMessage& m) {
    json j = as_json(m);
    if (j.is_object() && j.value("op", "") == "parameterValues") update = j;
    return !update.is_null();
  }));
  EXPECT_EQ(update["parameters"][0]["name"], "g.m.gain");
  EXPECT_EQ(update["parameters"][0]["value"], 3.5);
  // behaviour: so.value = gain * x = 7
  uint32_t sub = c.subscribe(c.find("/g/m/so")->id);
  bool seen = read_until(c, milliseconds(3000), [&](const LiveMessage& m) {
    LiveData d;
    return parse_data(m, d) && d.subscription == sub && json::parse(d.payload)["value"] == 7.0;
  });
  EXPECT_TRUE(seen) << "so.value never became 3.5 * 2";
  EXPECT_EQ(c.get_parameters({"g.m.gain"})[0].value, LiveValue(3.5));
  EXPECT_TRUE(mca::test::is_ok(c.set_parameter("g.m.count", 7)));
  EXPECT_TRUE(mca::test::is_ok(c.set_parameter("g.m.flag", true)));
  EXPECT_TRUE(mca::test::is_ok(c.set_parameter("g.m.label", "hello")));
  std::vector<LiveParameter> all = c.get_parameters({"g.m.count", "g.m.flag", "g.m.label"});
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].value, LiveValue(7));
  EXPECT_EQ(all[1].value, LiveValue(true));
  EXPECT_EQ(all[2].value, LiveValue("hello"));
}

TEST(Live, RefusedParameterChangesSayWhyAndChangeNothing) {
  Running r(loopback(true));
  LiveClient c(r.url());
  auto has = [](const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; };
  std::string e = c.set_parameter("g.m.size", 5).message();
  EXPECT_TRUE(has(e, "static")) << e;
  e = c.set_parameter("g.m.nope", 1).message();
  EXPECT_TRUE(has(e, "unknown parameter 'g.m.nope'")) << e;
  e = c.set_parameter("g.m.gain", "fast").message();
  EXPECT_TRUE(has(e, "give a number, not a string")) << e;
  e = c.set_parameter("g.m.gain", 11).message();
  EXPECT_TRUE(has(e, "10")) << e;  // the bound
  e = c.set_parameter("g.m.count", 2.5).message();
  EXPECT_TRUE(has(e, "whole number")) << e;
  e = c.set_parameter("g.m.flag", 1).message();
  EXPECT_TRUE(has(e, "true or false")) << e;
  std::vector<LiveParameter> ps = c.get_parameters({"g.m.size", "g.m.gain", "g.m.count", "g.m.flag"});
  ASSERT_EQ(ps.size(), 4u);
  EXPECT_EQ(ps[0].value, LiveValue(4));
  EXPECT_EQ(ps[1].value, LiveValue(1.0));
  EXPECT_EQ(ps[2].value, LiveValue(3));
  EXPECT_EQ(ps[3].value, LiveValue(false));
  EXPECT_DOUBLE_EQ(static_cast<LiveProbe&>(r.part->get("g.m")).gain(), 1.0);
}

TEST(Live, WritesAreOffUnlessAllowed) {
  Running r;  // allow_writes false
  LiveClient c(r.url());
  std::string e = c.set_parameter("g.m.gain", 2).message();
  EXPECT_NE(e.find("allow_writes"), std::string::npos) << e;
  c.advertise("/g/m/ci");
  json s = next_status(c);
  EXPECT_NE(s.value("message", "").find("allow_writes"), std::string::npos) << s.dump();
  EXPECT_DOUBLE_EQ(static_cast<LiveProbe&>(r.part->get("g.m")).gain(), 1.0);
}

TEST(Live, ClientPublishOverridesAnInputElement) {
  Running r(loopback(true));
  LiveClient c(r.url());
  uint32_t ch = c.advertise("/g/m/ci");
  c.publish(ch, R"({"offset": 5})");
  uint32_t sub = c.subscribe(c.find("/g/m/co")->id);
  bool seen = read_until(c, milliseconds(3000), [&](const LiveMessage& m) {
    LiveData d;
    return parse_data(m, d) && d.subscription == sub && json::parse(d.payload)["out"] == 5.0;
  });
  EXPECT_TRUE(seen) << "co.out never showed the published ci.offset";
  c.publish(ch, R"({"nope": 1})");
  json s = next_status(c);
  EXPECT_NE(s.value("message", "").find("no element 'nope'; elements: offset"), std::string::npos) << s.dump();
  c.advertise("/g/m/so");
  s = next_status(c);
  EXPECT_NE(s.value("message", "").find("inputs of a module only"), std::string::npos) << s.dump();
}

TEST(Live, AtMostMaxClientsAtATime) {
  LiveConfig cfg = loopback();
  Running r(cfg);
  std::vector<std::unique_ptr<LiveClient>> cs;
  for (int i = 0; i < 16; ++i) cs.push_back(std::make_unique<LiveClient>(r.url()));
  try {
    LiveClient extra(r.url());
    FAIL() << "a 17th client was accepted";
  } catch (const LiveError& e) {
    EXPECT_NE(std::string(e.what()).find("too many clients"), std::string::npos) << e.what();
  }
  EXPECT_EQ(r.server->clients(), 16u);
  cs.pop_back();
  // the server notices the closed connection, then takes a new client
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (r.server->clients() > 15 && Clock::now() < end) std::this_thread::yield();
  LiveClient again(r.url());
  EXPECT_TRUE(again.open());
}

TEST(Live, SlowClientLosesMessagesCountedNotTheLoop) {
  LiveConfig cfg = loopback();
  cfg.queue_mib = 0.0625;  // 64 KiB
  cfg.rate_hz = 1000;
  Running r(cfg, camera_part(320, 240));  // ~100 KB per PNG
  LiveClient c(r.url());
  const LiveChannel* img = c.find("/blackboards/img");
  for (int k = 0; k < 10; ++k) {  // the same image ten times over: ~10 x 50 fps of ~5 KB
    c.subscribe(img->id);
  }
  // not reading: the socket buffers fill, then the send queue
  const auto end = Clock::now() + scaled(std::chrono::seconds(10));
  while (r.server->dropped() == 0 && Clock::now() < end) std::this_thread::sleep_for(milliseconds(20));
  EXPECT_GT(r.server->dropped(), 0u);
  json s = next_status(c, scaled(milliseconds(5000)));
  EXPECT_NE(s.value("message", "").find("messages dropped: the send queue"), std::string::npos) << s.dump();
  std::ostringstream out;
  r.server->print_summary(out);
  EXPECT_NE(out.str().find("dropped (send queues)"), std::string::npos);
}

TEST(Live, StatisticsChannelOnceASecond) {
  Running r;
  LiveClient c(r.url());
  const LiveChannel* ch = c.find("/mcakit/stats");
  ASSERT_NE(ch, nullptr);
  json schema = json::parse(ch->schema);
  EXPECT_TRUE(schema["properties"]["loops"]["properties"].contains("fast"));
  EXPECT_TRUE(schema["properties"]["modules"]["properties"].contains("g.m"));
  uint32_t sub = c.subscribe(ch->id);
  auto got = collect(c, sub, milliseconds(2600));
  ASSERT_GE(got.size(), 2u);
  EXPECT_LE(got.size(), 3u);
  const json& last = got.back().second;
  EXPECT_GT(last["loops"]["fast"]["cycles"].get<double>(), 100);
  EXPECT_GE(last["loops"]["fast"]["wake_p99_us"].get<double>(), last["loops"]["fast"]["wake_p50_us"].get<double>());
  EXPECT_EQ(last["modules"]["g.m"]["faults"], 0);
  EXPECT_EQ(last["live"]["clients"], 1);
  EXPECT_GT(got.back().first, got.front().first);
}

TEST(Live, GraspPlanBoardIsImageAnnotationsOfTheLeftImage) {
  const BlackboardType* t = Registry::instance().find_blackboard("grasp_plan");
  ASSERT_NE(t, nullptr);
  ASSERT_NE(t->codec, nullptr);
  EXPECT_EQ(t->codec->schema_name, "foxglove.ImageAnnotations");
  json schema = json::parse(t->codec->schema);
  EXPECT_EQ(schema["required"], json::array({"circles", "points", "texts"}));
  EXPECT_EQ(schema["properties"]["points"]["items"]["required"],
            json::array({"timestamp", "type", "points", "outline_color", "outline_colors", "fill_color", "thickness"}));
  EXPECT_EQ(schema, json::parse(foxglove_schema("foxglove.ImageAnnotations")));  // the published one (tests/node compares it)
  auto board = make_board("grasp_plan", "plan");
  auto& b = typed_board<vision::GraspPlan>(board);
  vision::GraspPlan& p = b.begin_write();
  p.frame = 7;
  p.fingers = 2;
  p.accepted = 1;
  p.finger[0].accepted = true;
  p.finger[0].left = {100.5, 200.25};
  p.finger[0].normal = {1, 0};
  p.finger[0].region_points = 3;
  p.finger[0].region[0] = {100, 190};
  p.finger[0].region[1] = {100, 200};
  p.finger[0].region[2] = {100, 210};
  p.finger[1].left = {300, 200};
  p.finger[1].normal = {-1, 0};
  b.commit(TimePoint(1500000000));
  std::vector<unsigned char> raw(t->codec->snapshot_size(*board));
  size_t n = t->codec->snapshot(*board, raw.data(), raw.size());
  ASSERT_EQ(n, raw.size());
  std::string out;
  t->codec->encode(raw.data(), n, "plan", 2500000001ULL, out);
  json a = json::parse(out);
  ASSERT_EQ(a["circles"].size(), 2u);
  EXPECT_EQ(a["circles"][0]["position"], json({{"x", 100.5}, {"y", 200.25}}));
  EXPECT_EQ(a["circles"][0]["timestamp"], json({{"sec", 2}, {"nsec", 500000001}}));
  EXPECT_GT(a["circles"][0]["outline_color"]["g"].get<double>(), 0.5);  // accepted: green
  EXPECT_GT(a["circles"][1]["outline_color"]["r"].get<double>(), 0.5);  // not: red
  // the region of finger 0 (line strip), the two normals (line lists), the grasp line
  ASSERT_EQ(a["points"].size(), 4u);
  EXPECT_EQ(a["points"][0]["type"], 3);
  EXPECT_EQ(a["points"][0]["points"].size(), 3u);
  EXPECT_EQ(a["points"][1]["type"], 4);
  EXPECT_EQ(a["points"][1]["points"][1], json({{"x", 130.5}, {"y", 200.25}}));
  EXPECT_EQ(a["points"][3]["points"].size(), 2u);
  EXPECT_EQ(a["texts"][0]["text"], "frame 7: 1/2 grasp points matched");
  for (const char* k : {"circles", "points", "texts"})
    for (const auto& e : a[k])
      for (const auto& req : schema["properties"][k]["items"]["required"]) EXPECT_TRUE(e.contains(req)) << k << " " << req;
}
