// The DSACON32 protocol: the codec pinned with byte vectors, the decoder against corrupted
// and random input, and the driver against the simulator over TCP and a pty, with every kind
// of fault injected; the driver yields the same features as the simulated sensors.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <thread>

#include "support/source_path.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "tactile/dsacon_protocol.h"
#include "tactile/dsacon_sim.h"
#include "tactile/moments.h"
#include "tactile/patch.h"

using namespace mca;
using namespace mca::tactile;
using std::chrono::milliseconds;

TEST(DsaconCodec, CrcCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(dsa::crc16(reinterpret_cast<const uint8_t*>(s), 9), 0x6EB4);
  EXPECT_EQ(dsa::crc16(nullptr, 0), 0xFFFF) << "initial value, no final xor";
}

TEST(DsaconCodec, PacketsPinnedByteForByte) {
  std::vector<uint8_t> out;
  dsa::encode_packet(dsa::kQueryController, nullptr, 0, out);
  EXPECT_EQ(out, (std::vector<uint8_t>{0xAA, 0xAA, 0xAA, 0x01, 0x00, 0x00})) << "no CRC for an empty payload";
  out.clear();
  const uint8_t acq[3] = {0x81, 0xC8, 0x00};  // start | RLE, 200 frames/s
  dsa::encode_packet(dsa::kAcquisition, acq, 3, out);
  ASSERT_EQ(out.size(), 11u);
  EXPECT_EQ(std::vector<uint8_t>(out.begin(), out.begin() + 9), (std::vector<uint8_t>{0xAA, 0xAA, 0xAA, 0x03, 0x03, 0x00, 0x81, 0xC8, 0x00}));
  const uint8_t covered[6] = {0x03, 0x03, 0x00, 0x81, 0xC8, 0x00};
  const uint16_t crc = dsa::crc16(covered, 6);
  EXPECT_EQ(out[9], crc & 0xFF) << "CRC low byte first";
  EXPECT_EQ(out[10], crc >> 8);
}

TEST(DsaconCodec, FramesRawAndRle) {
  const uint16_t cells[6] = {5, 5, 5, 0, 0, 4095};
  std::vector<uint8_t> p;
  dsa::encode_frame(0x01020304, cells, 6, true, p);
  EXPECT_EQ(p, (std::vector<uint8_t>{0x04, 0x03, 0x02, 0x01, 0x01, 0x05, 0x30, 0x00, 0x20, 0xFF, 0x1F}))
      << "timestamp LE, RLE flag, units (3 x 5) (2 x 0) (1 x 4095)";
  uint16_t back[6];
  uint32_t ts;
  bool rle;
  ASSERT_TRUE(dsa::decode_frame(p.data(), p.size(), back, 6, ts, rle));
  EXPECT_TRUE(rle);
  EXPECT_EQ(ts, 0x01020304u);
  EXPECT_EQ(std::memcmp(back, cells, sizeof cells), 0);
  dsa::encode_frame(7, cells, 6, false, p);
  EXPECT_EQ(p, (std::vector<uint8_t>{0x07, 0, 0, 0, 0x00, 0x05, 0x00, 0x05, 0x00, 0x05, 0x00, 0x00, 0x00, 0x00, 0x00, 0xFF, 0x0F}));
  ASSERT_TRUE(dsa::decode_frame(p.data(), p.size(), back, 6, ts, rle));
  EXPECT_FALSE(rle);
  // runs longer than 15 split; sizes that do not match are refused
  std::vector<uint16_t> many(40, 9);
  dsa::encode_frame(0, many.data(), 40, true, p);
  EXPECT_EQ(p.size(), 5u + 2 * 3) << "15 + 15 + 10";
  EXPECT_FALSE(dsa::decode_frame(p.data(), p.size(), back, 6, ts, rle));
  const uint8_t zero_count[7] = {0, 0, 0, 0, 1, 0x05, 0x00};
  EXPECT_FALSE(dsa::decode_frame(zero_count, 7, back, 1, ts, rle)) << "a repeat count of 0 is invalid";
}

TEST(DsaconDecoder, ResynchronisesAfterEveryKindOfDamage) {
  std::vector<uint8_t> good;
  const uint8_t pl[4] = {1, 2, 3, 4};
  dsa::encode_packet(0x42, pl, 4, good);
  std::vector<uint8_t> stream = {0x00, 0x13, 0xAA, 0x37};  // garbage
  stream.insert(stream.end(), good.begin(), good.end());
  std::vector<uint8_t> bad_crc = good;
  bad_crc.at(bad_crc.size() - 1) ^= 1;  // (at(): GCC 12 misreads back() here)
  stream.insert(stream.end(), bad_crc.begin(), bad_crc.end());
  stream.insert(stream.end(), {0xAA, 0xAA, 0xAA, 0x00, 0xFF, 0xFF});  // impossible length
  stream.insert(stream.end(), good.begin(), good.begin() + 7);       // truncated
  stream.insert(stream.end(), good.begin(), good.end());
  stream.insert(stream.end(), good.begin(), good.end());
  dsa::Decoder d;
  int packets = 0;
  // byte by byte: the worst case for a streaming decoder
  for (uint8_t b : stream) {
    d.push(&b, 1);
    uint8_t id;
    const uint8_t* p;
    size_t len;
    while (d.next(id, p, len)) {
      EXPECT_EQ(id, 0x42);
      ASSERT_EQ(len, 4u);
      EXPECT_EQ(std::memcmp(p, pl, 4), 0);
      ++packets;
    }
  }
  EXPECT_EQ(packets, 3) << "the good packet, and the two after the damage (the truncated one swallowed the next)";
  EXPECT_GE(d.stats().crc_errors, 2u);
  EXPECT_GE(d.stats().bad_lengths, 1u);
  EXPECT_GE(d.stats().skipped_bytes, 4u);
}

TEST(DsaconDecoder, RandomBytesNeverCrashOrWedgeIt) {
  std::mt19937 rng(7);
  dsa::Decoder d;
  std::vector<uint8_t> good;
  const uint8_t pl[2] = {9, 9};
  dsa::encode_packet(0x05, pl, 2, good);
  int found = 0;
  for (int round = 0; round < 200; ++round) {
    std::vector<uint8_t> junk(1 + rng() % 700);
    for (auto& b : junk) b = (rng() % 4 == 0) ? 0xAA : uint8_t(rng());
    d.push(junk.data(), junk.size());
    d.push(good.data(), good.size());
    uint8_t id;
    const uint8_t* p;
    size_t len;
    while (d.next(id, p, len)) found += (id == 0x05 && len == 2 && p[0] == 9);
    EXPECT_LT(d.buffered(), 5 * dsa::kMaxPayload);
  }
  // a junk length may swallow a good packet now and then; most arrive
  EXPECT_GT(found, 150);
}

namespace {
struct DriverRig {
  Part part{"t"};
  Module* driver;
  Module* features[2];
  explicit DriverRig(const std::string& address, int timeout_ms = 300, std::vector<std::string> sets = {}) {
    part.add_loop("hand", LoopConfig{milliseconds(5)});
    Group& g = part.add_group("hand", "hand");
    driver = &g.add("tactile", Registry::instance().find_module("tactile.Dsacon32")->make(), "tactile.Dsacon32");
    for (int f = 0; f < 2; ++f)
      features[f] = &g.add("features" + std::to_string(f), Registry::instance().find_module("tactile.Features")->make(), "tactile.Features");
    g.connect("tactile.so[0:56]", "features0.si");
    g.connect("tactile.so[56:112]", "features1.si");
    part.set_initial_parameter("hand.tactile.address", address);
    part.set_initial_parameter("hand.tactile.timeout_ms", std::to_string(timeout_ms));
    part.set_initial_parameter("hand.tactile.backoff_ms", "20");
    for (const auto& kv : sets) part.set_initial_parameter("hand.tactile." + kv.substr(0, kv.find('=')), kv.substr(kv.find('=') + 1));
    // The loop runs on the simulated clock in this thread, so the test reads the modules'
    // vectors from the loop's own thread; the driver's I/O thread runs in real time.
    part.use_sim_clock(true);
    part.build();
  }
  double so(const std::string& name) const { return driver->so()[*driver->so().find(name)]; }
  // runs on the real clock until `pred` or the time limit
  template <class P>
  bool run_until(P pred, int ms = 3000) {
    if (!part.running()) part.start();
    for (int t = 0; t < ms; t += 10) {
      std::this_thread::sleep_for(milliseconds(10));
      part.run_for(milliseconds(10));
      if (pred()) return true;
    }
    return pred();
  }
};
}  // namespace

TEST(DsaconDriver, SameFeaturesAsTheSimulatedSensorsForTheSameContact) {
  SimulatorConfig c;
  c.force_n = 3.0;
  c.cu_mm = -2.3;
  c.cv_mm = 1.1;
  Dsacon32Simulator sim(c);
  sim.start();
  DriverRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.so("frames") > 20; })) << "no frames; last_error " << rig.so("last_error");
  rig.part.stop();
  EXPECT_EQ(rig.so("crc_errors"), 0.0);
  // the simulated gripper's pad model, noise-free, for the same contact
  double pad[56];
  render_patch(pad, 7, 8, c.cu_mm, c.cv_mm, c.force_n, c.model);
  for (double& v : pad) v = std::clamp(std::round(v), 0.0, 4095.0);
  TactileFeatures expect = compute_features(pad, 7, 8, TactileParams());
  for (int f = 0; f < 2; ++f) {
    const DataVector& so = rig.features[f]->so();
    EXPECT_NEAR(so[*so.find("force")], expect.force, 1e-9) << f;
    EXPECT_NEAR(so[*so.find("cog_x_mm")], expect.cog_x_mm, 1e-9);
    EXPECT_NEAR(so[*so.find("cog_y_mm")], expect.cog_y_mm, 1e-9);
    EXPECT_NEAR(so[*so.find("eccentricity")], expect.eccentricity, 1e-9);
    EXPECT_EQ(so[*so.find("cells")], double(expect.contact_cells));
    // and the contact where it was put: x = (cols - 1) / 2 * pitch + cu
    EXPECT_NEAR(so[*so.find("cog_x_mm")], 3.5 * 3.8 + c.cu_mm, 0.3);
  }
  sim.stop();
}

namespace mca::tactile {
void PrintTo(Fault f, std::ostream* os) { *os << to_string(f); }
}  // namespace mca::tactile

class DsaconFaults : public ::testing::TestWithParam<Fault> {};

TEST_P(DsaconFaults, CountedReportedAndSurvived) {
  SimulatorConfig c;
  c.fault = GetParam();
  c.fault_every = 5;
  c.silence_ms = 600;
  Dsacon32Simulator sim(c);
  sim.start();
  DriverRig rig(sim.address(), 250);
  const char* counter = nullptr;
  switch (GetParam()) {
    case Fault::kCrc: counter = "crc_errors"; break;
    case Fault::kTruncate: counter = "crc_errors"; break;
    case Fault::kGarbage: counter = "skipped_bytes"; break;
    case Fault::kLength: counter = "bad_lengths"; break;
    case Fault::kSilence: counter = "timeouts"; break;
    case Fault::kDisconnect: counter = "reconnects"; break;
    case Fault::kNone: break;
  }
  ASSERT_TRUE(rig.run_until([&] { return rig.so(counter) >= 2 && rig.so("frames") > 40; }, 8000))
      << to_string(GetParam()) << ": " << counter << " = " << rig.so(counter) << ", frames " << rig.so("frames");
  // data keeps flowing after the faults: new frames, and (between two faults: a disconnect
  // every 5th frame leaves the data invalid, hence zeroed, until the reconnect) valid ones
  // that show the simulated contact
  double frames = rig.so("frames");
  ASSERT_TRUE(rig.run_until([&] { return rig.so("frames") > frames + 10 && rig.so("valid") == 1.0; }, 3000));
  EXPECT_GT(rig.features[0]->so()[*rig.features[0]->so().find("force")], 2.5);
  rig.part.stop();
  EXPECT_EQ(rig.driver->stats().faults, 0u) << "faults of the link are counted, not thrown";
  sim.stop();
}

INSTANTIATE_TEST_SUITE_P(Kinds, DsaconFaults,
                         ::testing::Values(Fault::kCrc, Fault::kTruncate, Fault::kGarbage, Fault::kLength, Fault::kSilence,
                                           Fault::kDisconnect),
                         [](const ::testing::TestParamInfo<Fault>& i) { return std::string(to_string(i.param)); });

namespace {
double so_of(const Module* m, const std::string& name) { return m->so()[*m->so().find(name)]; }
double cell_sum(const Module* driver) {
  double s = 0;
  for (size_t i = 0; i < 112; ++i) s += driver->so()[i];
  return s;
}
}  // namespace

// Silence shorter than timeout_ms: the link stays "connected", but the data is stale after
// max_frame_age: valid = 0 and the cells zeroed (no stale contact), until frames return.
TEST(DsaconDriver, SilenceMakesTheDataInvalidAfterMaxFrameAge) {
  SimulatorConfig c;
  c.silence_ms = 1500;
  Dsacon32Simulator sim(c);
  sim.start();
  DriverRig rig(sim.address(), 5000, {"max_frame_age=100"});
  ASSERT_TRUE(rig.run_until([&] { return rig.so("valid") == 1 && rig.so("frames") > 10; })) << "last_error " << rig.so("last_error");
  EXPECT_GT(cell_sum(rig.driver), 0.0);
  sim.set_fault(Fault::kSilence, 1);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("valid") == 0; })) << "frame_age_ms " << rig.so("frame_age_ms");
  sim.set_fault(Fault::kNone, 1);
  EXPECT_EQ(rig.so("connected"), 1.0) << "silence shorter than timeout_ms: still connected";
  EXPECT_GT(rig.so("frame_age_ms"), 100.0);
  EXPECT_EQ(cell_sum(rig.driver), 0.0) << "stale cells are zeroed";
  rig.part.run_for(milliseconds(5));
  EXPECT_EQ(so_of(rig.features[0], "contact"), 0.0) << "and no stale contact downstream";
  ASSERT_TRUE(rig.run_until([&] { return rig.so("valid") == 1; }, 8000)) << "fresh frames make it valid again";
  EXPECT_GT(cell_sum(rig.driver), 0.0);
  rig.part.stop();
  std::ostringstream summary;
  rig.part.print_summary(summary);
  EXPECT_NE(summary.str().find("i/o health:"), std::string::npos) << summary.str();
  EXPECT_NE(summary.str().find("hand.tactile: frames "), std::string::npos) << summary.str();
  EXPECT_NE(summary.str().find("invalid spells "), std::string::npos) << summary.str();
  sim.stop();
}

// A disconnect: invalid while the link is down, valid again after the reconnect; the health
// line of the summary counts the reconnects.
TEST(DsaconDriver, DisconnectMakesTheDataInvalidUntilTheReconnect) {
  SimulatorConfig c;
  Dsacon32Simulator sim(c);
  sim.start();
  DriverRig rig(sim.address(), 300, {"max_frame_age=100", "backoff_ms=400"});
  ASSERT_TRUE(rig.run_until([&] { return rig.so("valid") == 1; })) << "last_error " << rig.so("last_error");
  sim.set_fault(Fault::kDisconnect, 1);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("valid") == 0; }));
  sim.set_fault(Fault::kNone, 1);
  EXPECT_EQ(cell_sum(rig.driver), 0.0);
  ASSERT_TRUE(rig.run_until([&] { return rig.so("valid") == 1 && rig.so("reconnects") >= 1; }, 8000));
  rig.part.stop();
  std::ostringstream summary;
  rig.part.print_summary(summary);
  const std::string h = summary.str();
  for (const char* k : {"frames ", "crc errors 0", "bad lengths 0", "timeouts ", "reconnects "}) EXPECT_NE(h.find(k), std::string::npos) << k << "\n" << h;
  sim.stop();
}

TEST(DsaconDriver, SaysUnderTheSimulatedClockThatItNeedsRealIo) {
  DriverRig rig("tcp:127.0.0.1:1");
  rig.part.start();
  rig.part.stop();
  EXPECT_NE(rig.part.rt_warning().find("module 'hand.tactile' (tactile.Dsacon32) does real-time I/O"), std::string::npos)
      << rig.part.rt_warning();
}

// A heat map that cannot be written is counted, said once, and shown in the summary.
TEST(HeatMap, WriteFailuresAreCountedAndSaidOnce) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("mca_hm_fail_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir / "tactile_last.png");  // a folder where the file should go
  std::filesystem::create_directories(dir / "tactile_0.png");
  std::filesystem::create_directories(dir / "tactile_2.png");
  Part part("t");
  part.add_loop("hand", LoopConfig{milliseconds(5)});
  part.add_group("hand", "hand").add("heatmap", Registry::instance().find_module("tactile.HeatMap")->make(), "tactile.HeatMap");
  part.set_initial_parameter("hand.heatmap.output_dir", dir.string());
  part.set_initial_parameter("hand.heatmap.every_n", "2");
  part.use_sim_clock(true);
  testing::internal::CaptureStderr();
  part.start();
  part.run_for(milliseconds(20));  // cycles 0..3: writes 0 and 2, both fail
  part.stop();                     // and the last
  const std::string err = testing::internal::GetCapturedStderr();
  std::ostringstream summary;
  part.print_summary(summary);
  std::filesystem::remove_all(dir);
  EXPECT_NE(err.find("cannot write"), std::string::npos) << err;
  EXPECT_EQ(err.find("cannot write", err.find("cannot write") + 1), std::string::npos) << "said once: " << err;
  EXPECT_NE(summary.str().find("hand.heatmap: png writes 3, failed 3 (first: cannot write"), std::string::npos) << summary.str();
}

TEST(DsaconDriver, SkipsUnsolicitedFramesWhileWaitingForReplies) {
  SimulatorConfig c;
  c.stream_on_connect = true;  // frames pour in before and between the configuration replies
  c.stream_rate = 1000;
  Dsacon32Simulator sim(c);
  sim.start();
  DriverRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.so("frames") > 20; })) << "last_error " << rig.so("last_error");
  rig.part.stop();
  EXPECT_EQ(rig.so("last_error"), 0.0) << "the handshake succeeded";
  EXPECT_EQ(rig.so("reconnects"), 0.0);
  sim.stop();
}

TEST(DsaconDriver, OverAPseudoTerminal) {
  SimulatorConfig c;
  c.use_pty = true;
  Dsacon32Simulator sim(c);
  sim.start();
  DriverRig rig(sim.address());
  ASSERT_TRUE(rig.run_until([&] { return rig.so("frames") > 20; })) << "last_error " << rig.so("last_error");
  rig.part.stop();
  EXPECT_GT(rig.features[1]->so()[*rig.features[1]->so().find("force")], 2.5);
  sim.stop();
}

TEST(DsaconDriver, NoControllerMeansConnectErrorsNotACrash) {
  DriverRig rig("tcp:127.0.0.1:1");  // nothing listens on port 1
  rig.run_until([] { return false; }, 300);
  rig.part.stop();
  EXPECT_EQ(rig.so("connected"), 0.0);
  EXPECT_EQ(rig.so("last_error"), 1.0);
  EXPECT_EQ(rig.so("frames"), 0.0);
}

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "mca/config.h"

TEST(DsaconPart, HandLoopAgainstTheSimulatorExecutable) {
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    dup2(out[1], 1);
    close(out[0]);
    execl(MCA_DSACON_SIM, MCA_DSACON_SIM, "--port", "0", "--force", "2.5", "--u", "3", "--seconds", "20", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  std::string line;
  char ch;
  while (read(out[0], &ch, 1) == 1 && ch != '\n') line += ch;
  size_t at = line.find("tcp:");
  ASSERT_NE(at, std::string::npos) << "simulator said: " << line;
  LoadOptions o;
  o.sets = {"hand.tactile.address=" + line.substr(at), "hand.heatmap.output_dir=" + std::string("/tmp/mca_dsacon_hm_") + std::to_string(getpid())};
  auto part = load_part(mca::test::source_path("config/grasp_dsacon.yaml"), o);
  part->use_sim_clock(true);  // the loop in this thread (see DriverRig); the driver's I/O in real time
  part->start();
  const Module& f0 = part->get("hand.features0");
  for (int i = 0; i < 300 && f0.so()[*f0.so().find("contact")] < 1; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
    part->run_for(milliseconds(10));
  }
  // and some more frames (waited for, not a fixed time: a loaded machine delivers them later)
  const Module& drv = part->get("hand.tactile");
  for (int i = 0; i < 300 && drv.so()[*drv.so().find("frames")] <= 10.0; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
    part->run_for(milliseconds(10));
  }
  part->stop();
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  close(out[0]);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the simulator stops cleanly on SIGTERM";
  double pad[56];
  render_patch(pad, 7, 8, 3.0, 0.0, 2.5, PatchModel());
  for (double& v : pad) v = std::clamp(std::round(v), 0.0, 4095.0);
  TactileFeatures expect = compute_features(pad, 7, 8, TactileParams());  // cells under the threshold do not count
  EXPECT_NEAR(f0.so()[*f0.so().find("force")], expect.force, 1e-9);
  EXPECT_NEAR(f0.so()[*f0.so().find("cog_x_mm")], expect.cog_x_mm, 1e-9);
  EXPECT_NEAR(f0.so()[*f0.so().find("cog_x_mm")], 3.5 * 3.8 + 3.0, 0.3);
  EXPECT_GT(part->get("hand.tactile").so()[*part->get("hand.tactile").so().find("frames")], 10.0);
  std::filesystem::remove_all(std::string("/tmp/mca_dsacon_hm_") + std::to_string(getpid()));
}
