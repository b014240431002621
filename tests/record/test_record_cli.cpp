// Recording from the command line: `mca run --record`, `mca mcap info|echo|recover`, an
// independent reader (Node: @mcap/core's McapIndexedReader), Ctrl-C and kill -9 while recording.
// Processes are waited for by their readiness line "mca: running" or by what they write, never
// by a fixed delay.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "mca/mcap.h"
#include "tools/cli_support.h"

namespace {

using mca::test::Result;
// Runs `cmd` through the shell in the source folder; stdout and stderr together.
Result sh(const std::string& cmd) { return mca::test::run(cmd); }

std::string tmp(const std::string& name) {
  return ::testing::TempDir() + "mca_reccli_" + std::to_string(getpid()) + "_" + name;
}

const std::string kMca = MCA_TOOL;
const std::string kNodeDir = std::string(MCA_SOURCE_DIR) + "/tests/node";

// A running part (real clock): started, its stderr read until "mca: running".
struct Child {
  pid_t pid = -1;
  int err_fd = -1, out_fd = -1;
  std::string err, out;
  int status = 0;

  explicit Child(std::vector<std::string> args) {
    int o[2], e[2];
    EXPECT_EQ(pipe(o), 0);
    EXPECT_EQ(pipe(e), 0);
    pid = fork();
    if (pid == 0) {
      dup2(o[1], 1);
      dup2(e[1], 2);
      close(o[0]);
      close(e[0]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(o[1]);
    close(e[1]);
    out_fd = o[0];
    err_fd = e[0];
  }
  // Reads until `text` appeared on stderr (true) or the child closed it (false).
  bool wait_for(const std::string& text) {
    while (err.find(text) == std::string::npos) {
      pollfd fds[2] = {{err_fd, POLLIN, 0}, {out_fd, POLLIN, 0}};
      if (poll(fds, 2, 30000) <= 0) return false;
      for (int i = 0; i < 2; ++i) {
        if (!(fds[i].revents & (POLLIN | POLLHUP))) continue;
        char buf[4096];
        ssize_t n = read(fds[i].fd, buf, sizeof buf);
        if (n <= 0 && i == 0) return err.find(text) != std::string::npos;
        if (n > 0) (i == 0 ? err : out).append(buf, size_t(n));
      }
    }
    return true;
  }
  void finish() {
    char buf[4096];
    ssize_t n;
    while ((n = read(out_fd, buf, sizeof buf)) > 0) out.append(buf, size_t(n));
    while ((n = read(err_fd, buf, sizeof buf)) > 0) err.append(buf, size_t(n));
    close(out_fd);
    close(err_fd);
    waitpid(pid, &status, 0);
  }
};

// The number of complete chunks a file being written holds so far.
size_t complete_chunks(const std::string& path) {
  try {
    mca::mcap::Reader r(path, true);
    size_t n = 0;
    (void)r.scan([&](uint8_t op, std::string_view, uint64_t) { n += op == mca::mcap::kChunk; });  // torn or not
    return n;
  } catch (const mca::mcap::Error&) {
    return 0;
  }
}

// Runs the Node reader on `file` with the expectations `expect` (JSON text).
Result node_check(const std::string& file, const std::string& expect) {
  const std::string e = tmp("expect.json");
  std::ofstream(e) << expect;
  if (access((kNodeDir + "/node_modules/@mcap/core").c_str(), F_OK) != 0)
    return {99, "tests/node/node_modules is missing: run tools/setup.sh (npm ci in tests/node)"};
  Result r = sh("node " + kNodeDir + "/check_mcap.mjs " + file + " " + e);
  std::remove(e.c_str());
  return r;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

// `mca mcap echo --csv` gives the values the part itself printed (its --trace), row by row.
TEST(RecordCli, InfoAndEchoShowWhatThePartPrinted) {
  const std::string f = tmp("axis.mcap"), trace = tmp("axis.csv");
  Result run = sh(kMca + " run config/axis_part.yaml --sim-clock -d 1s -q --record " + f + " --trace " + trace +
                  " --probe axis.servo.plant.so.position --probe axis.servo.plant.so.velocity");
  ASSERT_EQ(run.code, 0) << run.out;
  Result info = sh(kMca + " mcap info " + f);
  ASSERT_EQ(info.code, 0) << info.out;
  EXPECT_NE(info.out.find("messages:    "), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("/axis/servo/plant/so"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("time:        0.000000000 .. 0.999000000 s"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("chunks:      1 (zstd 1)"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("dropped:     0"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("mcakit: clock=simulated"), std::string::npos) << info.out;
  Result echo = sh(kMca + " mcap echo " + f + " /axis/servo/plant/so --csv");
  ASSERT_EQ(echo.code, 0) << echo.out;
  std::ifstream tf(trace);
  std::string ttext((std::istreambuf_iterator<char>(tf)), {});
  auto e = csv_rows(echo.out), t = csv_rows(ttext);
  ASSERT_EQ(e.size(), 1001u);
  ASSERT_EQ(t.size(), 1001u);
  EXPECT_EQ(e[0], (std::vector<std::string>{"time_s", "seq", "position", "velocity"}));
  for (size_t i = 1; i < e.size(); ++i) {
    ASSERT_EQ(e[i].size(), 4u) << i;
    ASSERT_EQ(t[i].size(), 4u) << i;
    EXPECT_NEAR(std::stod(e[i][0]), std::stod(t[i][0]), 1e-9) << i;
    EXPECT_EQ(e[i][1], t[i][1]) << i;  // sequence = cycle
    for (int k : {2, 3}) {
      const double a = std::stod(e[i][size_t(k)]), b = std::stod(t[i][size_t(k)]);  // the trace prints 12 digits
      EXPECT_NEAR(a, b, 1e-11 * std::max(1.0, std::fabs(b))) << i << " " << k;
    }
  }
  Result plain = sh(kMca + " mcap echo " + f + " /axis/servo/plant/so | head -2");
  EXPECT_NE(plain.out.find("0.000000000 0 {\"position\":"), std::string::npos) << plain.out;
  Result bad = sh(kMca + " mcap echo " + f + " /nope");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("has no topic '/nope'; topics: /planner/waypoints/so, /planner/waypoints/co"), std::string::npos) << bad.out;
  std::remove(f.c_str());
  std::remove(trace.c_str());
}

class NodeReader : public ::testing::TestWithParam<std::string> {};

// The grasp part recorded with each compression reads in @mcap/core: summary, counts,
// schemas, and a few messages against the values the part printed.
TEST_P(NodeReader, ReadsTheGraspPartsRecording) {
  const std::string c = GetParam();
  const std::string f = tmp("grasp_" + c + ".mcap"), trace = tmp("grasp_" + c + ".csv");
  Result run = sh(kMca + " run config/grasp_part.yaml --sim-clock -d 1s -q --record " + f + " --record-compression " + c +
                  " --trace " + trace + " --probe hand.controller.so.grasp_error --probe hand.controller.so.state_time");
  ASSERT_EQ(run.code, 0) << run.out;
  std::ifstream tf(trace);
  auto rows = csv_rows(std::string((std::istreambuf_iterator<char>(tf)), {}));
  ASSERT_EQ(rows.size(), 201u);  // 5 ms hand loop, 1 s
  std::string values;
  for (size_t i : {size_t(1), size_t(50), size_t(120), size_t(200)})
    values += std::string(values.empty() ? "" : ",") + "[" + rows[i][1] + ",{\"grasp_error\":" + rows[i][2] +
              ",\"state_time\":" + rows[i][3] + "}]";
  const std::string expect = "{\"compression\":\"" + c +
                             "\",\"tolerance\":1e-10,"
                             "\"counts\":{\"/hand/controller/so\":200,\"/hand/gripper/so\":200,"
                             "\"/vision/matcher/so\":31,\"/blackboards/left_image\":31,\"/blackboards/right_image\":31},"
                             "\"schemas\":{\"/hand/controller/so\":\"mca.grasp.Controller.so\","
                             "\"/blackboards/left_image\":\"foxglove.CompressedImage\"},"
                             "\"values\":{\"/hand/controller/so\":[" + values + "]},"
                             "\"metadata\":[\"mcakit\",\"mcakit.drops\"]}";
  Result n = node_check(f, expect);
  EXPECT_EQ(n.code, 0) << n.out;
  const size_t channels = mca::mcap::Reader(f).channels.size();  // both readers see the same channels
  EXPECT_GT(channels, 15u);
  EXPECT_NE(n.out.find("node reader: OK: " + std::to_string(channels) + " channels"), std::string::npos) << n.out;
  EXPECT_NE(n.out.find("4 messages compared"), std::string::npos) << n.out;
  std::remove(f.c_str());
  std::remove(trace.c_str());
}

INSTANTIATE_TEST_SUITE_P(Compression, NodeReader, ::testing::Values("zstd", "lz4", "none"));

// Ctrl-C on the real clock: the file is complete and indexed (our reader and Node's).
TEST(RecordCli, CtrlCEndsWithACompleteIndexedFile) {
  const std::string f = tmp("ctrlc.mcap");
  Child c({MCA_AXIS_PART, MCA_SOURCE_DIR "/config/axis_part.yaml", "--record", f, "--record-compression", "lz4"});
  ASSERT_TRUE(c.wait_for("mca: running\n")) << c.err;
  // some data first: the first chunk (1 s) reached the file
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (complete_chunks(f) < 1 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // polls the file's condition, with a deadline
  ASSERT_GE(complete_chunks(f), 1u) << "no chunk reached the file within 30 s";
  kill(c.pid, SIGINT);
  c.finish();
  ASSERT_TRUE(WIFEXITED(c.status)) << c.err;
  EXPECT_EQ(WEXITSTATUS(c.status), 0) << c.err;
  EXPECT_NE(c.out.find("record: " + f + ": "), std::string::npos) << c.out;
  mca::mcap::Reader r(f);
  ASSERT_TRUE(r.has_summary());
  ASSERT_TRUE(r.statistics);
  EXPECT_GT(r.statistics->message_count, 1000u);
  EXPECT_GE(r.chunks.size(), 2u);
  uint64_t servo = 0;
  for (const auto& kv : r.channels)
    if (kv.second.topic == "/axis/servo/plant/so") servo = r.statistics->channel_message_counts[kv.first];
  // every cycle of the servo loop the part counted in its summary is in the file
  std::smatch m;
  ASSERT_TRUE(std::regex_search(c.out, m, std::regex("\nservo +1 ms +([0-9]+) "))) << c.out;
  EXPECT_EQ(servo, std::stoull(m[1].str())) << c.out;
  EXPECT_NE(c.out.find(", 0 dropped"), std::string::npos) << c.out;
  Result n = node_check(f, "{\"compression\":\"lz4\",\"counts\":{\"/axis/servo/plant/so\":" + std::to_string(servo) +
                               "},\"metadata\":[\"mcakit\",\"mcakit.drops\"]}");
  EXPECT_EQ(n.code, 0) << n.out;
  std::remove(f.c_str());
}

// kill -9 while recording: `mca mcap info` says the file is incomplete and how to recover it;
// `mca mcap recover` keeps every complete chunk; the result reads in both readers.
TEST(RecordCli, KillNineThenRecover) {
  const std::string f = tmp("killed.mcap"), out = tmp("recovered.mcap"), cfg = tmp("killed.yaml");
  std::ofstream(cfg) << "include: " MCA_SOURCE_DIR "/config/axis_part.yaml\nrecord: {file: " << f
                     << ", chunk_interval: 20ms, compression: zstd}\n";
  Child c({MCA_AXIS_PART, cfg});
  ASSERT_TRUE(c.wait_for("mca: running\n")) << c.err;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  size_t chunks = 0;
  while ((chunks = complete_chunks(f)) < 5 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polls the file's condition, with a deadline
  ASSERT_GE(chunks, 5u);
  kill(c.pid, SIGKILL);
  c.finish();
  ASSERT_TRUE(WIFSIGNALED(c.status));
  chunks = complete_chunks(f);  // what the file holds now

  Result info = sh(kMca + " mcap info " + f);
  EXPECT_EQ(info.code, 1) << info.out;
  EXPECT_NE(info.out.find("incomplete: no Footer"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("mca mcap recover"), std::string::npos) << info.out;

  Result rec = sh(kMca + " mcap recover " + f + " " + out);
  ASSERT_EQ(rec.code, 0) << rec.out;
  EXPECT_NE(rec.out.find(" in " + std::to_string(chunks) + " chunks"), std::string::npos) << rec.out << " (" << chunks << ")";
  // every message of the complete chunks
  uint64_t in_chunks = 0;
  {
    mca::mcap::Reader torn(f, true);
    std::string records;
    mca::Status complete = torn.scan([&](uint8_t op, std::string_view content, uint64_t offset) {
      if (op != mca::mcap::kChunk) return;
      torn.chunk_records(content, offset, records);
      std::string_view rs(records);
      for (size_t pos = 0; pos + 9 <= rs.size();) {
        uint64_t len;
        std::memcpy(&len, rs.data() + pos + 1, 8);
        in_chunks += rs[pos] == char(mca::mcap::kMessage);
        pos += 9 + len;
      }
    });
    EXPECT_FALSE(complete.ok()) << "a killed writer leaves no Footer";
  }
  mca::mcap::Reader r(out);
  ASSERT_TRUE(r.statistics);
  EXPECT_EQ(r.statistics->message_count, in_chunks);
  EXPECT_GT(in_chunks, 0u);
  Result info2 = sh(kMca + " mcap info " + out);
  EXPECT_EQ(info2.code, 0) << info2.out;
  EXPECT_NE(info2.out.find("mcakit.recovered"), std::string::npos) << info2.out;
  uint64_t servo = 0;
  for (const auto& kv : r.channels)
    if (kv.second.topic == "/axis/servo/plant/so") servo = r.statistics->channel_message_counts[kv.first];
  Result n = node_check(out, "{\"compression\":\"zstd\",\"counts\":{\"/axis/servo/plant/so\":" + std::to_string(servo) +
                                 "},\"metadata\":[\"mcakit\",\"mcakit.recovered\"]}");
  EXPECT_EQ(n.code, 0) << n.out;
  for (const auto& p : {f, out, cfg}) std::remove(p.c_str());
}

// Damaged and wrong files: exit code 1 and a message that says what is wrong; never a signal.
TEST(RecordCli, BadFilesGiveAClearErrorNeverACrash) {
  const std::string good = tmp("good.mcap");
  ASSERT_EQ(sh(kMca + " run config/axis_part.yaml --sim-clock -d 200ms -q --record " + good).code, 0);
  std::ifstream gf(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(gf)), {});
  struct Case {
    std::string name, content, expect;
  };
  std::vector<Case> cases = {
      {"zero", "", "empty file (0 bytes)"},
      {"magic", "GIF89a" + bytes.substr(6), "not an MCAP file"},
      {"truncated", bytes.substr(0, bytes.size() * 2 / 3), "incomplete: no Footer"},
      {"tail", bytes.substr(0, bytes.size() - 3), "incomplete: no Footer"},
  };
  for (const auto& c : cases) {
    const std::string p = tmp("bad_" + c.name + ".mcap");
    std::ofstream(p, std::ios::binary) << c.content;
    for (const std::string cmd : {" mcap info ", " mcap echo "}) {
      Result r = sh(kMca + cmd + p + (cmd == " mcap echo " ? " /axis/servo/plant/so" : ""));
      EXPECT_EQ(r.code, 1) << c.name << cmd << r.out;
      EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.name << cmd << r.out;
    }
    std::remove(p.c_str());
  }
  Result missing = sh(kMca + " mcap info " + tmp("does_not_exist.mcap"));
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.out.find("cannot open: No such file or directory"), std::string::npos) << missing.out;
  Result dir = sh(kMca + " mcap info /tmp");
  EXPECT_EQ(dir.code, 1);
  EXPECT_NE(dir.out.find("not a regular file"), std::string::npos) << dir.out;
  std::remove(good.c_str());
}

TEST(RecordCli, UsageAndConfigErrors) {
  Result h = sh(kMca + " mcap --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("recover IN OUT"), std::string::npos) << h.out;
  EXPECT_EQ(sh(kMca + " mcap").code, 2);
  EXPECT_EQ(sh(kMca + " mcap info").code, 2);
  EXPECT_EQ(sh(kMca + " mcap frobnicate x").code, 2);
  Result r = sh(kMca + " run --help");
  EXPECT_NE(r.out.find("--record-select"), std::string::npos) << r.out;
  r = sh(kMca + " run config/axis_part.yaml --sim-clock -d 10ms --record /tmp/x.mcap --record-select hand");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("must start with '/'"), std::string::npos) << r.out;
  r = sh(kMca + " run config/axis_part.yaml --sim-clock -d 10ms --record-select '/hand/*'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("need --record FILE"), std::string::npos) << r.out;
  const std::string f = tmp("sel.mcap");
  r = sh(kMca + " run config/axis_part.yaml --sim-clock -d 10ms --record " + f + " --record-select '/hand/*'");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("--record-select /hand/*: record select pattern '/hand/*' matches no channel; channels: "
                       "/planner/waypoints/so, /planner/waypoints/co"),
            std::string::npos)
      << r.out;
  // mca check validates a config's record: with file and line, like the rest of the config
  const std::string cfg = tmp("check_sel.yaml");
  std::ofstream(cfg) << "include: " MCA_SOURCE_DIR "/config/axis_part.yaml\nrecord:\n  file: x.mcap\n  select: [/axis/*, /hand/*]\n";
  r = sh(kMca + " check " + cfg);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(cfg + ":4:21: record select pattern '/hand/*' matches no channel"), std::string::npos) << r.out;
  std::ofstream(cfg) << "include: " MCA_SOURCE_DIR "/config/axis_part.yaml\nrecord:\n  file: x.mcap\n  compression: gzip\n";
  r = sh(kMca + " check " + cfg);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(cfg + ":4:16: unknown compression 'gzip'"), std::string::npos) << r.out;
  std::remove(cfg.c_str());
  r = sh(kMca + " run config/axis_part.yaml --sim-clock -d 10ms --record /nonexistent-dir/x.mcap");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot create '/nonexistent-dir/x.mcap'"), std::string::npos) << r.out;
  std::remove(f.c_str());
}

// A recording that hits the file size limit: reported once; the part goes on, or with
// record.required stops with exit code 5.
TEST(RecordCli, WriteFailureGoesOnOrStopsWhenRequired) {
  const std::string f = tmp("limited.mcap"), cfg = tmp("limited.yaml"), cfg2 = tmp("required.yaml");
  std::ofstream(cfg) << "include: " MCA_SOURCE_DIR "/config/axis_part.yaml\nrecord: {file: " << f << ", chunk_interval: 10ms}\n";
  std::ofstream(cfg2) << "include: " MCA_SOURCE_DIR "/config/axis_part.yaml\nrecord: {file: " << f
                      << ", chunk_interval: 10ms, required: true}\n";
  Result r = sh("ulimit -f 64; " + kMca + " run " + cfg + " -d 1s");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("failed: cannot write '" + f + "': File too large; the part goes on without recording"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("summary (real clock) ==="), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(failed: cannot write"), std::string::npos) << r.out;
  r = sh("ulimit -f 64; " + kMca + " run " + cfg2 + " -d 60s");
  EXPECT_EQ(r.code, 5) << r.out;
  EXPECT_NE(r.out.find("record.required is set: stopping the part"), std::string::npos) << r.out;
  for (const auto& p : {f, cfg, cfg2}) std::remove(p.c_str());
}

namespace {
// The lines of `mca mcap echo FILE TOPIC` (time, sequence, JSON).
std::string echo_of(const std::string& file, const std::string& topic) {
  Result r = sh(kMca + " mcap echo " + file + " " + topic);
  EXPECT_EQ(r.code, 0) << r.out;
  return r.out;
}

// The Table 1 block the stereo matcher prints at the end of a run.
std::string table1(const std::string& out) {
  size_t a = out.find("Table 1");
  if (a == std::string::npos) return "";
  std::istringstream in(out.substr(a));
  std::string line, t;
  std::getline(in, t);  // the title, then its indented rows
  while (std::getline(in, line) && line.rfind("  ", 0) == 0) t += "\n" + line;
  return t;
}
}  // namespace

// The grasp part's images recorded, then replayed into the vision pipeline without the
// synthetic head (config/stereo_grasp_replay.yaml): the same features, grasp points and
// stereo matches, bit for bit (the JSON of every message is the same text), and Table 1.
TEST(Replay, RecordedGraspImagesGiveTheSameGraspPointsBitForBit) {
  const std::string rec = tmp("grasp_images.mcap"), again = tmp("replayed.mcap");
  Result a = sh(kMca + " run config/grasp_part.yaml --sim-clock -d 1s --record " + rec +
                " --record-select '/blackboards/*' --record-select '/vision/*' --set vision.overlay.every_n=0"
                " --set hand.heatmap.every_n=0");
  ASSERT_EQ(a.code, 0) << a.out;
  Result b = sh(kMca + " run config/stereo_grasp_replay.yaml --sim-clock -d 1s --set vision.head.file=" + rec +
                " --set vision.overlay.every_n=0 --record " + again + " --record-select '/vision/*'");
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_NE(b.out.find("vision.head: played 31 of 31 vector messages, 62 of 62 images"), std::string::npos) << b.out;
  for (const char* t : {"/vision/left_features/so", "/vision/right_features/so", "/vision/planner/so", "/vision/matcher/so"}) {
    const std::string x = echo_of(rec, t), y = echo_of(again, t);
    EXPECT_EQ(std::count(x.begin(), x.end(), '\n'), 31) << t;
    EXPECT_EQ(x, y) << t;
  }
  // the planner did plan: grasp points are there (not all zero)
  EXPECT_NE(echo_of(rec, "/vision/planner/so").find("\"u0\":"), std::string::npos);
  ASSERT_NE(table1(a.out), "") << a.out;
  EXPECT_EQ(table1(a.out), table1(b.out));
  std::remove(rec.c_str());
  std::remove(again.c_str());
}

// A vector topic plays into the replay module's so, element by element, in the recorded cycles.
TEST(Replay, VectorsPlayByElementNameAtTheRecordedTimes) {
  const std::string rec = tmp("axis_src.mcap"), again = tmp("axis_again.mcap"), cfg = tmp("replay_axis.yaml");
  ASSERT_EQ(sh(kMca + " run config/axis_part.yaml --sim-clock -d 500ms -q --record " + rec).code, 0);
  std::ofstream(cfg) << "loops: {servo: {period: 1ms}}\ngroups:\n  g:\n    loop: servo\n    modules:\n"
                        "      r: {type: replay.Mcap, params: {file: " << rec << ", topic: /axis/servo/plant/so}}\n";
  Result m = sh(kMca + " modules replay.Mcap");
  EXPECT_NE(m.out.find("replay.Mcap"), std::string::npos) << m.out;
  Result r = sh(kMca + " run " + cfg + " --sim-clock -d 500ms -q --record " + again);
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string x = echo_of(rec, "/axis/servo/plant/so"), y = echo_of(again, "/g/r/so");
  EXPECT_EQ(std::count(x.begin(), x.end(), '\n'), 500);
  EXPECT_EQ(x, y);
  for (const auto& p : {rec, again, cfg}) std::remove(p.c_str());
}

// replay.Mcap on bad input: a configuration error that names the file and says what is wrong.
TEST(Replay, BadRecordingsAreConfigurationErrors) {
  const std::string cfg = tmp("replay_bad.yaml"), f = tmp("replay_bad.mcap"), good = tmp("replay_good.mcap");
  ASSERT_EQ(sh(kMca + " run config/axis_part.yaml --sim-clock -d 100ms -q --record " + good).code, 0);
  auto check = [&](const std::string& topic, const std::string& expect, const std::string& label) {
    std::ofstream(cfg) << "loops: {servo: {period: 1ms}}\ngroups:\n  g:\n    loop: servo\n    modules:\n"
                          "      r: {type: replay.Mcap, params: {file: " << f << ", topic: " << topic << "}}\n";
    Result r = sh(kMca + " check " + cfg);
    EXPECT_EQ(r.code, 1) << label << ": " << r.out;
    EXPECT_NE(r.out.find(expect), std::string::npos) << label << ": " << r.out;
    EXPECT_NE(r.out.find(cfg + ":6:"), std::string::npos) << label << ": " << r.out;
  };
  std::ofstream(f) << "";
  check("/axis/servo/plant/so", "empty file (0 bytes)", "zero-length");
  std::ifstream gf(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(gf)), {});
  std::ofstream(f, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  check("/axis/servo/plant/so", "incomplete: no Footer", "truncated");
  std::ofstream(f, std::ios::binary) << bytes;
  check("/axis/servo/plant/si", "has no topic '/axis/servo/plant/si'; topics: ", "unknown topic");
  for (const auto& p : {cfg, f, good}) std::remove(p.c_str());
}
