// Recording in process: channels of a part, the taps, the MCAP writer and reader, the
// Recorder under the simulated clock (every message, in order, with the values an observer
// saw), and damaged files (a clear mcap::Error, never a crash or a hang).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "mca/channels.h"
#include "mca/config.h"
#include "mca/mcap.h"
#include "mca/recorder.h"
#include "mca/registry.h"

using namespace mca;
using std::chrono::milliseconds;
using json = nlohmann::json;

namespace {

// Values with all their digits (sines, thirds), a unit and a description per element.
class Wave : public Module {
 public:
  SoElement a{this, "a", "m", 0.0, "a sine"};
  SoElement b{this, "b", "s", 0.0, "cycle / 3"};
  CoElement c{this, "c", "", 0.0, ""};
  void sense() override {
    a.set(std::sin(double(cycle()) * 0.1) * 1e-3);
    b.set(double(cycle()) / 3.0);
  }
  void control() override { c.set(-double(cycle()) * 1.1); }
};

class Camera : public Module {
 public:
  BlackboardWriter<cv::Mat> out{this, "img"};
  void sense() override {
    cv::Mat& m = out.begin_write();
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(x + cycle()), uchar(y * 3), uchar(x ^ y));
    out.commit();
  }
};

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "mca_record_" + std::to_string(getpid()) + "_" + name;
}

std::unique_ptr<BlackboardBase> image_board(const std::string& name, int w, int h, const std::string& format = "bgr8") {
  BlackboardOptions o;
  o.values = {{"type", "image"}, {"width", std::to_string(w)}, {"height", std::to_string(h)}, {"format", format}};
  return Registry::instance().find_blackboard("image")->make(name, o);
}

// fast (1 ms): w1 (Wave); slow (3 ms): w2 (Wave) and a camera writing a 32x24 image.
struct TwoLoops {
  Part part{"rec"};
  explicit TwoLoops(bool camera = false, const std::string& format = "bgr8") {
    part.add_loop("fast", LoopConfig{milliseconds(1)});
    part.add_loop("slow", LoopConfig{milliseconds(3)});
    part.add_group("f", "fast").add<Wave>("w1");
    Group& s = part.add_group("s", "slow");
    s.add<Wave>("w2");
    if (camera) {
      s.add<Camera>("cam");
      part.add_blackboard(image_board("img", 32, 24, format));
    }
    part.build();
    part.use_sim_clock(true);
  }
};

std::map<std::string, std::vector<std::pair<mcap::Message, std::string>>> read_all(const std::string& path) {
  mcap::Reader r(path);
  std::map<std::string, std::vector<std::pair<mcap::Message, std::string>>> out;
  r.read_messages([&](const mcap::Message& m) {
    out[r.channels.at(m.channel_id).topic].push_back({m, std::string(m.data)});
    return true;
  });
  return out;
}

// The values of the file's Metadata record `name` (empty when it has none).
std::map<std::string, std::string> metadata(mcap::Reader& r, const std::string& name) {
  for (const auto& m : r.metadata())
    if (m.name == name) return m.values;
  return {};
}

}  // namespace

TEST(Channels, OneTopicPerVectorWithElementNamesAndUnits) {
  TwoLoops t(true);
  std::vector<Channel> ch = part_channels(t.part);
  std::vector<std::string> topics;
  for (const auto& c : ch) topics.push_back(c.topic);
  EXPECT_EQ(topics, (std::vector<std::string>{"/f/w1/so", "/f/w1/co", "/s/w2/so", "/s/w2/co", "/blackboards/img"}));
  EXPECT_EQ(ch[0].loop, "fast");
  EXPECT_EQ(ch[2].loop, "slow");
  EXPECT_EQ(ch[4].loop, "slow");  // the writer's loop
  EXPECT_EQ(ch[4].schema_name, "foxglove.CompressedImage");
  json s = json::parse(ch[0].schema);
  EXPECT_EQ(s["type"], "object");
  EXPECT_EQ(s["properties"]["a"]["type"], "number");
  EXPECT_EQ(s["properties"]["a"]["description"], "m: a sine");
  EXPECT_EQ(s["properties"]["b"]["description"], "s: cycle / 3");
  EXPECT_EQ(ch[0].schema_name, "mca.vector.so");  // added in code: no registered type name
  json img = json::parse(ch[4].schema);
  for (const char* f : {"timestamp", "frame_id", "data", "format"}) EXPECT_TRUE(img["properties"].contains(f)) << f;
  EXPECT_EQ(img["properties"]["timestamp"]["properties"]["nsec"]["maximum"], 999999999);
  EXPECT_EQ(img["required"], json::parse(R"(["timestamp","frame_id","data","format"])"));
  EXPECT_EQ(img["properties"]["data"]["contentEncoding"], "base64");
  EXPECT_EQ(select_channels(ch, {"/s/*"}).size(), 2u);
  EXPECT_EQ(select_channels(ch, {"/f/w1/s?", "/blackboards/*"}).size(), 2u);
  EXPECT_TRUE(topic_matches("/*/so", "/a/b/so"));  // '*' crosses '/'
  EXPECT_FALSE(topic_matches("/a/*/co", "/a/b/so"));
}

TEST(Channels, JsonNumbersReadBackExactly) {
  std::string s;
  for (double v : {0.1, 1.0 / 3.0, -2.5e-300, 1e308, 123456789.0, 0.0}) {
    s.clear();
    append_json_number(s, v);
    EXPECT_EQ(std::stod(s), v) << s;
  }
  s.clear();
  append_json_number(s, std::nan(""));
  EXPECT_EQ(s, "null");
  std::string b64 = base64_encode(reinterpret_cast<const unsigned char*>("hello!?"), 7), back;
  EXPECT_EQ(b64, "aGVsbG8hPw==");
  ASSERT_TRUE(base64_decode(b64, back));
  EXPECT_EQ(back, "hello!?");
  EXPECT_FALSE(base64_decode("aGV*bG8=", back));
  EXPECT_FALSE(base64_decode("abc", back));
}

// Nobody drains: the ring keeps the oldest snapshots it has room for and counts the rest.
TEST(ChannelTaps, WhatTheRingsCannotTakeIsDroppedAndCounted) {
  TwoLoops t;
  ChannelTaps taps(t.part, select_channels(part_channels(t.part), {"/f/w1/so"}), 16 * 24);  // the minimum: 16 snapshots
  t.part.start();
  t.part.run_for(milliseconds(100));  // 100 cycles of the fast loop
  EXPECT_EQ(taps.dropped(0), 100u - 16u);
  std::vector<std::string> got;
  EXPECT_EQ(taps.drain([&](const TapMessage& m) { got.push_back(*m.data); }).messages, 16u);
  ASSERT_EQ(got.size(), 16u);
  EXPECT_EQ(json::parse(got[15])["b"], 15.0 / 3.0);
  t.part.run_for(milliseconds(5));
  got.clear();
  taps.drain([&](const TapMessage& m) { got.push_back(*m.data); });
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(json::parse(got[0])["b"], 100.0 / 3.0);
  t.part.stop();
}

class RoundTrip : public ::testing::TestWithParam<std::string> {};

// Every message of every channel, in order, at its cycle's time, with the values an observer
// of the same elements saw; several chunks (small chunk size), the chosen compression.
TEST_P(RoundTrip, EveryMessageInOrderWithTheObservedValues) {
  TwoLoops t;
  Observer& obs = t.part.observe("fast", {"f.w1.so.a", "f.w1.so.b", "f.w1.co.c"}, 1 << 12);
  RecordConfig rc;
  rc.file = temp_path("roundtrip_" + GetParam() + ".mcap");
  rc.compression = GetParam();
  rc.chunk_mib = 0.01;  // ~10 KB chunks
  Recorder rec(t.part, rc);
  t.part.start();
  rec.start();
  t.part.run_for(milliseconds(600));
  t.part.stop();
  rec.stop();
  EXPECT_FALSE(rec.failed()) << rec.error();
  EXPECT_EQ(rec.dropped(), 0u);

  std::vector<std::vector<double>> seen;
  std::vector<TimePoint> times;
  while (std::optional<Sample> s = obs.pop()) {
    seen.push_back(s->values.to_vector());
    times.push_back(s->time);
  }
  ASSERT_EQ(seen.size(), 600u);

  auto all = read_all(rc.file);
  ASSERT_EQ(all["/f/w1/so"].size(), 600u);
  ASSERT_EQ(all["/f/w1/co"].size(), 600u);
  EXPECT_EQ(all["/s/w2/so"].size(), 200u);
  for (size_t i = 0; i < 600; ++i) {
    const auto& [m, data] = all["/f/w1/so"][i];
    EXPECT_EQ(m.sequence, i);
    EXPECT_EQ(m.log_time, uint64_t(times[i].count()));
    json j = json::parse(data);
    EXPECT_EQ(j["a"].get<double>(), seen[i][0]) << i;  // bit for bit
    EXPECT_EQ(j["b"].get<double>(), seen[i][1]) << i;
    EXPECT_EQ(json::parse(all["/f/w1/co"][i].second)["c"].get<double>(), seen[i][2]) << i;
  }
  mcap::Reader r(rc.file);
  ASSERT_TRUE(r.has_summary());
  ASSERT_TRUE(r.statistics);
  EXPECT_EQ(r.statistics->message_count, 600u + 600u + 200u + 200u);
  EXPECT_EQ(r.statistics->start_time, 0u);
  EXPECT_EQ(r.statistics->end_time, 599000000u);
  EXPECT_GT(r.chunks.size(), 3u);
  for (const auto& c : r.chunks) EXPECT_EQ(c.compression, GetParam() == "none" ? "" : GetParam());
  EXPECT_EQ(r.schemas.size(), 4u);  // a schema per vector (its title names the module)
  std::map<std::string, std::string> md;
  for (const auto& m : r.metadata())
    for (const auto& kv : m.values) md[m.name + "." + kv.first] = kv.second;
  EXPECT_EQ(md["mcakit.clock"], "simulated");
  EXPECT_EQ(md["mcakit.drops.total"], "0");
  std::remove(rc.file.c_str());
}

INSTANTIATE_TEST_SUITE_P(Compression, RoundTrip, ::testing::Values("none", "zstd", "lz4"));

// On the real clock the recorder drains the rings from its own thread while the loops run
// theirs: every cycle of both loops arrives (nothing dropped), with wall-clock log times.
TEST(Recorder, RealClockRecordsEveryCycleFromItsOwnThread) {
  TwoLoops t;
  t.part.use_sim_clock(false);
  RecordConfig rc;
  rc.file = temp_path("realclock.mcap");
  rc.compression = "lz4";
  rc.chunk_interval = milliseconds(50);
  Recorder rec(t.part, rc);
  const uint64_t wall_before = uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                            std::chrono::system_clock::now().time_since_epoch()).count());
  t.part.start();
  rec.start();
  t.part.run_for(milliseconds(300));
  t.part.stop();
  rec.stop();
  EXPECT_FALSE(rec.failed()) << rec.error();
  EXPECT_EQ(rec.dropped(), 0u);
  const uint64_t fast = t.part.loop("fast")->stats().cycles, slow = t.part.loop("slow")->stats().cycles;
  auto all = read_all(rc.file);
  EXPECT_EQ(all["/f/w1/so"].size(), fast);
  EXPECT_EQ(all["/s/w2/co"].size(), slow);
  EXPECT_EQ(rec.messages(), 2 * fast + 2 * slow);
  ASSERT_FALSE(all["/f/w1/so"].empty());
  EXPECT_GE(all["/f/w1/so"].front().first.log_time + 5000000, wall_before);  // the wall clock (5 ms slack)
  for (size_t i = 0; i < all["/f/w1/so"].size(); ++i) {
    EXPECT_EQ(all["/f/w1/so"][i].first.sequence, i);
    EXPECT_EQ(json::parse(all["/f/w1/so"][i].second)["b"].get<double>(), double(i) / 3.0) << i;
  }
  mcap::Reader r(rc.file);
  EXPECT_GE(r.chunks.size(), 3u);  // 50 ms chunks of a 300 ms run
  std::remove(rc.file.c_str());
}

// Chunks close by log time too: 1 s of a 1 kHz loop with a 100 ms interval is ~10 chunks.
TEST(Recorder, ChunksCloseEveryIntervalOfLogTime) {
  TwoLoops t;
  RecordConfig rc;
  rc.file = temp_path("interval.mcap");
  rc.select = {"/f/w1/so"};
  rc.chunk_interval = milliseconds(100);
  Recorder rec(t.part, rc);
  t.part.start();
  rec.start();
  t.part.run_for(milliseconds(1000));
  t.part.stop();
  rec.stop();
  mcap::Reader r(rc.file);
  EXPECT_EQ(r.chunks.size(), 10u);
  for (const auto& c : r.chunks) EXPECT_LT(c.end_time - c.start_time, 100000000u);
  std::remove(rc.file.c_str());
}

// A recorder that falls behind (here: not started while the part runs 20 s of virtual time)
// keeps what its bounded rings hold and counts the rest per channel: in dropped() and in the
// file's mcakit.drops Metadata record, which mca mcap info shows.
TEST(Recorder, DropsAreCountedPerChannelInTheFile) {
  TwoLoops t;
  RecordConfig rc;
  rc.file = temp_path("drops.mcap");
  rc.max_pending_mib = 1;  // rings of 1 MiB: 16384 snapshots of each loop (3 doubles and a time)
  Recorder rec(t.part, rc);
  t.part.start();
  t.part.run_for(std::chrono::seconds(20));  // 20000 fast cycles, 6667 slow ones
  rec.start();
  t.part.run_for(milliseconds(3));  // the first of these cycles still finds the ring full
  t.part.stop();
  rec.stop();
  EXPECT_EQ(rec.dropped(), 2u * (20001u - 16384u));  // /f/w1/so and /f/w1/co; the slow loop fits
  mcap::Reader r(rc.file);
  std::map<std::string, std::string> drops = metadata(r, "mcakit.drops");
  EXPECT_EQ(drops["total"], std::to_string(2 * (20001 - 16384)));
  EXPECT_EQ(drops["/f/w1/so"], std::to_string(20001 - 16384));
  EXPECT_EQ(drops["/f/w1/co"], std::to_string(20001 - 16384));
  EXPECT_EQ(drops.count("/s/w2/so"), 0u);
  auto all = read_all(rc.file);
  EXPECT_EQ(all["/f/w1/so"].size(), 16384u + 2u);
  EXPECT_EQ(all["/s/w2/so"].size(), 6667u + 1u);
  std::remove(rc.file.c_str());
}

// A paused recording has a gap: the cycles run while it was paused are not in the file, the
// others are, with their values; nothing is counted as dropped; the file's "mcakit.pauses"
// record and the summary say how often it paused. What came before the pause is in a chunk
// of its own, closed at the pause (the chunk interval, 1 s, is longer than the whole run).
TEST(Recorder, APausedRecordingHasAGapAndDropsNothing) {
  TwoLoops t;
  RecordConfig rc;
  rc.file = temp_path("paused.mcap");
  rc.select = {"/f/w1/so"};
  Recorder rec(t.part, rc);
  t.part.start();
  rec.start();
  auto cycles = [&] { return t.part.loop("fast")->stats().cycles; };
  t.part.run_for(milliseconds(100));
  const uint64_t before = cycles();
  const int64_t paused_at = t.part.sim_now().count();  // run_for(d) runs the cycles before now() + d
  rec.pause();
  rec.pause();  // idempotent: one pause
  EXPECT_TRUE(rec.paused());
  t.part.run_for(milliseconds(100));
  const uint64_t resumed = cycles();
  const int64_t resumed_at = t.part.sim_now().count();
  rec.resume();
  EXPECT_FALSE(rec.paused());
  t.part.run_for(milliseconds(100));
  const uint64_t after = cycles() - resumed;
  t.part.stop();
  rec.stop();
  ASSERT_GT(before, 0u);
  ASSERT_GT(resumed, before);
  ASSERT_GT(after, 0u);
  EXPECT_EQ(rec.dropped(), 0u);
  const auto all = read_all(rc.file);
  const auto& m = all.at("/f/w1/so");
  ASSERT_EQ(m.size(), before + after);
  for (size_t i = 0; i < m.size(); ++i) {
    const int64_t at = int64_t(m[i].first.log_time);
    EXPECT_TRUE(at < paused_at || at >= resumed_at) << "message " << i << " at " << at << " ns, paused "
                                                    << paused_at << "-" << resumed_at;
    const uint64_t cycle = i < before ? i : resumed + (i - before);  // the cycle it was taken in
    EXPECT_EQ(json::parse(m[i].second)["b"].get<double>(), double(cycle) / 3.0) << i;
  }
  mcap::Reader r(rc.file);
  std::map<std::string, std::string> pauses = metadata(r, "mcakit.pauses");
  EXPECT_EQ(pauses["count"], "1");
  ASSERT_EQ(r.chunks.size(), 2u);
  EXPECT_LT(int64_t(r.chunks[0].end_time), paused_at);
  EXPECT_GE(int64_t(r.chunks[1].start_time), resumed_at);
  std::ostringstream summary;
  rec.print_summary(summary);
  EXPECT_NE(summary.str().find(", paused 1 time"), std::string::npos) << summary.str();
  std::remove(rc.file.c_str());
}

// An image board: foxglove.CompressedImage with a PNG that decodes to the image, bit for bit.
TEST(Recorder, ImagesAreCompressedImagePngsOfTheBoard) {
  TwoLoops t(true);
  RecordConfig rc;
  rc.file = temp_path("images.mcap");
  rc.select = {"/blackboards/*"};
  Recorder rec(t.part, rc);
  t.part.start();
  rec.start();
  t.part.run_for(milliseconds(30));  // 10 cycles of the slow loop
  auto last = t.part.blackboard_as<cv::Mat>("img").read();
  cv::Mat expected = last->clone();
  last.release();
  t.part.stop();
  rec.stop();
  auto all = read_all(rc.file);
  ASSERT_EQ(all.size(), 1u);
  auto& imgs = all["/blackboards/img"];
  ASSERT_EQ(imgs.size(), 10u);
  json j = json::parse(imgs.back().second);
  EXPECT_EQ(j["format"], "png");
  EXPECT_EQ(j["frame_id"], "img");
  EXPECT_EQ(j["timestamp"]["sec"], 0);
  EXPECT_EQ(j["timestamp"]["nsec"], 27000000);
  std::string png;
  ASSERT_TRUE(base64_decode(j["data"].get<std::string>(), png));
  cv::Mat got = cv::imdecode(cv::Mat(1, int(png.size()), CV_8UC1, png.data()), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(got.size(), expected.size());
  ASSERT_EQ(got.type(), expected.type());
  EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0.0);
  std::remove(rc.file.c_str());
}

// An rgb8 board is recorded as a PNG in the right colours (PNG encoders take BGR), and
// replay.Mcap turns it back into RGB: the board gets the recorded pixels.
TEST(Recorder, RgbImagesKeepTheirColoursThroughRecordingAndReplay) {
  const std::string file = temp_path("rgb.mcap"), cfg = temp_path("rgb.yaml");
  cv::Mat first;
  {
    TwoLoops t(true, "rgb8");
    RecordConfig rc;
    rc.file = file;
    rc.select = {"/blackboards/img"};
    Recorder rec(t.part, rc);
    t.part.start();
    rec.start();
    t.part.run_for(milliseconds(3));  // one camera frame
    first = t.part.blackboard_as<cv::Mat>("img").read()->clone();
    t.part.stop();
    rec.stop();
  }
  auto all = read_all(file);
  ASSERT_EQ(all["/blackboards/img"].size(), 1u);
  std::string png;
  ASSERT_TRUE(base64_decode(json::parse(all["/blackboards/img"][0].second)["data"].get<std::string>(), png));
  cv::Mat bgr = cv::imdecode(cv::Mat(1, int(png.size()), CV_8UC1, png.data()), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(5, 7)[2], first.at<cv::Vec3b>(5, 7)[0]);  // R is R
  EXPECT_EQ(bgr.at<cv::Vec3b>(5, 7)[0], first.at<cv::Vec3b>(5, 7)[2]);
  std::ofstream(cfg) << "loops: {l: {period: 3ms}}\nblackboards: {img: {type: image, width: 32, height: 24, format: rgb8}}\n"
                        "groups:\n  g:\n    loop: l\n    modules:\n"
                        "      r: {type: replay.Mcap, params: {file: " << file << "}, blackboards: {image0: img}}\n";
  auto part = load_part(cfg);
  part->use_sim_clock(true);
  part->start();
  part->run_for(milliseconds(3));
  auto got = part->blackboard_as<cv::Mat>("img").read();
  ASSERT_TRUE(got.valid());
  EXPECT_EQ(cv::norm(*got, first, cv::NORM_INF), 0.0);
  got.release();
  part->stop();
  std::remove(file.c_str());
  std::remove(cfg.c_str());
}

TEST(Recorder, ASelectPatternThatMatchesNothingNamesItAndTheTopics) {
  TwoLoops t;
  RecordConfig rc;
  rc.file = temp_path("never.mcap");
  rc.select = {"/f/*", "/hand/*"};
  rc.where_of["select.1"] = SourceLocation{"part.yaml", 7, 12};
  try {
    Recorder rec(t.part, rc);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("part.yaml:7:12"), std::string::npos) << m;
    EXPECT_NE(m.find("'/hand/*' matches no channel"), std::string::npos) << m;
    EXPECT_NE(m.find("/f/w1/so, /f/w1/co, /s/w2/so"), std::string::npos) << m;
  }
}

TEST(Recorder, AFileThatCannotBeCreatedIsAClearError) {
  TwoLoops t;
  RecordConfig rc;
  rc.file = "/nonexistent-dir/run.mcap";
  try {
    Recorder rec(t.part, rc);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create '/nonexistent-dir/run.mcap': No such file or directory"),
              std::string::npos)
        << e.what();
  }
}

// Disk full (here: the file size limit, EFBIG): the error is said once, recording stops, the
// part goes on and its observers see every cycle.
TEST(Recorder, DiskFullStopsTheRecordingNotThePart) {
  TwoLoops t;
  Observer& obs = t.part.observe("fast", {"f.w1.so.b"}, 4096);
  RecordConfig rc;
  rc.file = temp_path("full.mcap");
  rc.chunk_mib = 0.01;
  struct rlimit old;
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  auto old_handler = signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = 40000;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  ::testing::internal::CaptureStderr();
  {
    Recorder rec(t.part, rc);
    t.part.start();
    rec.start();
    t.part.run_for(milliseconds(600));
    t.part.stop();
    rec.stop();
    EXPECT_TRUE(rec.failed());
    EXPECT_NE(rec.error().find("File too large"), std::string::npos) << rec.error();
    EXPECT_GT(rec.dropped(), 0u);
  }
  std::string err = ::testing::internal::GetCapturedStderr();
  setrlimit(RLIMIT_FSIZE, &old);
  signal(SIGXFSZ, old_handler);
  EXPECT_NE(err.find("failed: "), std::string::npos) << err;
  EXPECT_EQ(err.find("failed: "), err.rfind("failed: ")) << "said once: " << err;
  EXPECT_NE(err.find("the part goes on without recording"), std::string::npos) << err;
  EXPECT_EQ(t.part.loops()[0]->stats().cycles, 600u);
  size_t n = 0;
  while (obs.pop()) ++n;
  EXPECT_EQ(n, 600u);
  std::remove(rc.file.c_str());
}

// A file deleted while recording: the writes would go on into nothing; the recorder says so.
TEST(Recorder, AFileDeletedWhileRecordingIsAnError) {
  TwoLoops t;
  RecordConfig rc;
  rc.file = temp_path("vanishing.mcap");
  rc.chunk_mib = 0.01;
  ::testing::internal::CaptureStderr();
  Recorder rec(t.part, rc);
  t.part.start();
  rec.start();
  t.part.run_for(milliseconds(100));
  EXPECT_FALSE(rec.failed());
  ASSERT_EQ(std::remove(rc.file.c_str()), 0);
  t.part.run_for(milliseconds(300));
  t.part.stop();
  rec.stop();
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(rec.failed());
  EXPECT_NE(rec.error().find("was deleted while recording"), std::string::npos) << rec.error();
  EXPECT_EQ(err.find("failed: "), err.rfind("failed: ")) << "said once: " << err;
  EXPECT_EQ(t.part.loops()[0]->stats().cycles, 400u);
}

TEST(RecordConfigKey, ValidatedWithFileAndLine) {
  auto load = [](const std::string& record) {
    const std::string path = temp_path("cfg.yaml");
    std::ofstream(path) << "loops:\n  l: {period: 1ms}\ngroups:\n  g:\n    loop: l\n    modules:\n"
                           "      p: {type: sim.Axis1D}\n" << record;
    try {
      auto part = load_part(path);
      std::remove(path.c_str());
      return std::string("OK ") + record_config(static_cast<const Part&>(*part)).file + " " + record_config(static_cast<const Part&>(*part)).compression;
    } catch (const ConfigError& e) {
      std::remove(path.c_str());
      return std::string(e.what());
    }
  };
  EXPECT_NE(load("record: {file: run.mcap, compression: lz4}\n").find("OK /"), std::string::npos);
  EXPECT_NE(load("record: {file: run.mcap, compression: lz4}\n").find("run.mcap lz4"), std::string::npos);
  std::string e = load("record: {file: run.mcap, compression: brotli}\n");
  EXPECT_NE(e.find("cfg.yaml:8:"), std::string::npos) << e;
  EXPECT_NE(e.find("brotli"), std::string::npos) << e;
  EXPECT_NE(e.find("none, zstd, lz4"), std::string::npos) << e;
  e = load("record: {file: run.mcap, selekt: [/a]}\n");
  EXPECT_NE(e.find("cfg.yaml:8:"), std::string::npos) << e;
  EXPECT_NE(e.find("selekt"), std::string::npos) << e;
  e = load("record: {file: run.mcap, select: [hand]}\n");
  EXPECT_NE(e.find("must start with '/'"), std::string::npos) << e;
  e = load("record: {select: [/hand/*]}\n");
  EXPECT_NE(e.find("needs a 'file'"), std::string::npos) << e;
  e = load("record: {file: run.mcap, max_pending_mib: 0}\n");
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  e = load("record: {file: run.mcap, chunk_interval: 5}\n");
  EXPECT_NE(e.find("chunk_interval"), std::string::npos) << e;
}

// ---- the reader against damaged files --------------------------------------------------

namespace {

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void spit(const std::string& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// What a tool does with a file: open, read every message and the metadata.
std::string read_or_error(const std::string& path) {
  try {
    mcap::Reader r(path);
    size_t n = 0;
    r.read_messages([&](const mcap::Message&) {
      ++n;
      return true;
    });
    r.metadata();
    return "OK " + std::to_string(n);
  } catch (const mcap::Error& e) {
    return e.what();
  }
}

// A small valid file: 3 channels, 200 messages in several chunks.
std::string valid_file(const std::string& compression) {
  const std::string p = temp_path("valid_" + compression + ".mcap");
  mcap::WriterOptions o;
  o.compression = *mcap::parse_compression(compression);
  o.chunk_bytes = 2000;
  mcap::Writer w(p, o);
  uint16_t s = w.add_schema("s", "jsonschema", "{}");
  uint16_t c[3] = {w.add_channel(s, "/a", "json"), w.add_channel(s, "/b", "json"), w.add_channel(0, "/c", "json")};
  for (uint32_t i = 0; i < 200; ++i) {
    std::string d = "{\"x\":" + std::to_string(i) + "}";
    w.write(c[i % 3], i, i * 1000, i * 1000, d.data(), d.size());
  }
  w.add_metadata("m", {{"k", "v"}});
  w.finish();
  return p;
}

}  // namespace

TEST(McapReader, ReadsWhatTheWriterWrote) {
  for (const char* c : {"none", "zstd", "lz4"}) {
    std::string p = valid_file(c);
    EXPECT_EQ(read_or_error(p), "OK 200") << c;
    mcap::Reader r(p);
    EXPECT_EQ(r.channels.size(), 3u);
    EXPECT_GT(r.chunks.size(), 2u);
    ASSERT_EQ(r.metadata().size(), 1u);
    EXPECT_EQ(r.metadata()[0].values.at("k"), "v");
    std::remove(p.c_str());
  }
}

namespace {
size_t open_descriptors() {
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) n += !e.path().empty();
  return n;
}
}  // namespace

// A file refused in the constructor closes its descriptor (found by fuzzing: after a few
// thousand bad files the process had none left).
TEST(McapReader, RefusedFilesLeaveNoOpenDescriptor) {
  const std::string p = temp_path("leak.mcap");
  spit(p, "\x89MCAP0\r\nnot really");
  const size_t before = open_descriptors();
  for (int i = 0; i < 200; ++i) EXPECT_NE(read_or_error(p).find("at offset"), std::string::npos);
  EXPECT_EQ(open_descriptors(), before);
  std::remove(p.c_str());
}

TEST(McapReader, CrcIsZlibs) {
  EXPECT_EQ(mcap::crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(mcap::crc32("", 0), 0u);
  uint32_t part = mcap::crc32("1234", 4);
  EXPECT_EQ(mcap::crc32("56789", 5, part), 0xCBF43926u);
}

TEST(McapReader, DamagedFilesGiveClearErrors) {
  const std::string good_path = valid_file("none");
  const std::string good = slurp(good_path);
  const std::string p = temp_path("bad.mcap");
  auto expect_error = [&](const std::string& bytes, const std::string& what, const std::string& label) {
    spit(p, bytes);
    std::string r = read_or_error(p);
    EXPECT_NE(r.find(what), std::string::npos) << label << ": " << r;
    EXPECT_EQ(r.find("OK"), std::string::npos) << label;
  };
  expect_error("", "empty file (0 bytes)", "zero-length");
  expect_error("hello world, not mcap at all", "not an MCAP file", "wrong magic");
  expect_error(good.substr(0, 5), "not an MCAP file", "five bytes");
  expect_error(good.substr(0, good.size() - 1), "incomplete: no Footer", "last byte cut");
  expect_error(good.substr(0, good.size() / 2), "incomplete: no Footer", "cut in half");
  {  // the first chunk's CRC flipped: the chunk's data no longer matches it
    std::string b = good;
    mcap::Reader r(good_path);
    const uint64_t crc_at = r.chunks[0].offset + 9 + 8 + 8 + 8;
    b[crc_at] = char(b[crc_at] ^ 0x55);
    expect_error(b, "chunk CRC mismatch", "bad chunk CRC");
  }
  {  // one byte inside the first chunk's records changed
    std::string b = good;
    mcap::Reader r(good_path);
    const uint64_t at = r.chunks[0].offset + 9 + 8 + 8 + 8 + 4 + 4 + 0 + 8 + 40;
    b[at] = char(b[at] ^ 0x01);
    expect_error(b, "chunk CRC mismatch", "bad chunk data");
  }
  {  // a summary byte: the summary CRC
    std::string b = good;
    b[b.size() - 8 - 29 - 30] ^= 0x10;
    expect_error(b, "summary CRC mismatch", "bad summary CRC");
  }
  {  // unknown compression: the chunk record names "brot" (summary CRC recomputed by no one:
     // the chunk index still says "", so the reader sees the chunk's own field)
    std::string b = slurp(valid_file("zstd"));
    size_t at = b.find("zstd");
    ASSERT_NE(at, std::string::npos);
    b.replace(at, 4, "brot");
    expect_error(b, "unknown compression 'brot' (known: none, zstd, lz4)", "unknown compression");
  }
  {  // lying lengths: the first chunk's record length, the header's, the footer's summary start
    mcap::Reader r(good_path);
    std::string b = good;
    const uint64_t len_at = r.chunks[0].offset + 1;
    b[len_at + 6] = char(0x7f);
    expect_error(b, "does not point at a chunk record", "lying chunk length");
    b = good;
    b[8 + 1 + 7] = char(0x40);
    expect_error(b, "Header length", "lying header length");
    b = good;
    b[b.size() - 8 - 20 + 5] = char(0x7f);
    expect_error(b, "summary_start", "lying summary start");
  }
  std::remove(p.c_str());
  std::remove(good_path.c_str());
}

// 100 random mutations (byte flips, cuts, inserted junk) of valid files with each compression:
// every one reads or fails with an mcap::Error; none crashes, hangs or throws anything else.
TEST(McapReader, HundredRandomMutationsNeverCrash) {
  std::mt19937 rng(1234);
  const std::string p = temp_path("mutant.mcap");
  int errors = 0, total = 0;
  for (const char* c : {"none", "zstd", "lz4"}) {
    const std::string src = valid_file(c);
    const std::string good = slurp(src);
    for (int i = 0; i < 100; ++i) {
      std::string b = good;
      const int kind = int(rng() % 4);
      if (kind == 0) {
        for (int k = 0; k < 1 + int(rng() % 4); ++k) b[rng() % b.size()] = char(rng());
      } else if (kind == 1) {
        b.resize(rng() % b.size());
      } else if (kind == 2) {
        b.insert(rng() % b.size(), std::string(1 + rng() % 16, char(rng())));
      } else {  // a length field somewhere near a record start set to a huge value
        size_t at = rng() % (b.size() - 8);
        uint64_t v = uint64_t(rng()) << 32 | rng();
        std::memcpy(&b[at], &v, 8);
      }
      spit(p, b);
      std::string r;
      try {
        r = read_or_error(p);
      } catch (const std::exception& e) {
        ADD_FAILURE() << c << " mutation " << i << " threw a non-mcap exception: " << e.what();
        continue;
      }
      ++total;
      if (r.rfind("OK", 0) != 0) {
        ++errors;
        EXPECT_NE(r.find(p), std::string::npos) << "the error names the file: " << r;
      }
    }
    std::remove(src.c_str());
  }
  EXPECT_EQ(total, 300);
  EXPECT_GT(errors, 200);  // most mutations are caught (by CRCs, lengths, magic)
  std::remove(p.c_str());
}

// What a killed writer leaves: complete chunks, then a torn one. recover keeps the complete ones.
TEST(McapRecover, KeepsEveryCompleteChunk) {
  const std::string good = slurp(valid_file("zstd"));
  mcap::Reader whole(temp_path("valid_zstd.mcap"));
  ASSERT_GT(whole.chunks.size(), 3u);
  const auto& third = whole.chunks[2];
  // cut inside the third chunk: two chunks (with their message indexes) survive
  const std::string in = temp_path("torn.mcap"), out = temp_path("recovered.mcap");
  spit(in, good.substr(0, third.offset + third.length / 2));
  EXPECT_NE(read_or_error(in).find("incomplete"), std::string::npos);
  mcap::RecoverReport rep = mcap::recover(in, out, mcap::Compression::kLz4);
  EXPECT_EQ(rep.chunks, 2u);
  EXPECT_NE(rep.stopped.find("cut short"), std::string::npos) << rep.stopped;
  size_t in_two = 0;
  {
    mcap::Reader r(temp_path("valid_zstd.mcap"));
    size_t k = 0;
    std::string recs;
    (void)k;
    r.read_messages([&](const mcap::Message& m) {
      in_two += m.log_time < third.start_time;
      return true;
    });
  }
  EXPECT_EQ(rep.messages, in_two);
  EXPECT_EQ(read_or_error(out), "OK " + std::to_string(in_two));
  mcap::Reader r(out);
  EXPECT_EQ(r.channels.size(), 3u);
  EXPECT_EQ(r.chunks[0].compression, "lz4");
  std::remove(in.c_str());
  std::remove(out.c_str());
  std::remove(temp_path("valid_zstd.mcap").c_str());
}

// replay.Mcap reading 100 random mutations of a recording: it loads, or refuses with a
// ConfigError; never a crash, a hang or another exception.
TEST(ReplayModule, HundredMutatedRecordingsNeverCrash) {
  const std::string src = temp_path("replay_src.mcap"), p = temp_path("replay_mutant.mcap"), cfg = temp_path("replay.yaml");
  {
    TwoLoops t;
    RecordConfig rc;
    rc.file = src;
    rc.chunk_mib = 0.005;
    Recorder rec(t.part, rc);
    t.part.start();
    rec.start();
    t.part.run_for(milliseconds(200));
    t.part.stop();
    rec.stop();
  }
  std::ofstream(cfg) << "loops: {l: {period: 1ms}}\ngroups:\n  g:\n    loop: l\n    modules:\n"
                        "      r: {type: replay.Mcap, params: {file: " << p << ", topic: /f/w1/so}}\n";
  const std::string good = slurp(src);
  spit(p, good);
  {
    auto part = load_part(cfg);
    EXPECT_EQ(part->get("g.r").so().names(), "a, b");
  }
  std::mt19937 rng(99);
  int refused = 0;
  for (int i = 0; i < 100; ++i) {
    std::string b = good;
    if (i % 2) b.resize(rng() % b.size());
    else for (int k = 0; k < 3; ++k) b[rng() % b.size()] = char(rng());
    spit(p, b);
    try {
      load_part(cfg);
    } catch (const ConfigError& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("replay: "), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutation " << i << ": not a ConfigError: " << e.what();
    }
  }
  EXPECT_GT(refused, 80);
  for (const auto& f : {src, p, cfg}) std::remove(f.c_str());
}
