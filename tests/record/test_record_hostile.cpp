// Hostile inputs to replay.Mcap and to `record:`: recordings that are not what the replay
// config says (a non-numeric start time, an image topic played as a vector, a schema naming
// an element twice, 20,000 elements, a FIFO), and record targets that must be refused (the
// part's own config, include or input files, a FIFO, a directory) or that fail (a missing
// directory, /dev/full, /proc): always exit 1 (5 for a required recording that fails) with
// the file:line of the config entry, within a timeout and a memory limit, nothing overwritten.
#include <sys/stat.h>

#include "hostile_support.h"
#include "mca/mcap.h"

using namespace mca::test::hostile;
namespace mcap = mca::mcap;

namespace {

// A recording with one channel `topic` of schema (name, data), channel metadata `md`, one
// message `msg` and the "mcakit" metadata `start` (none when empty).
std::string recording(const std::string& p, const std::string& topic, const std::string& schema_name,
                      const std::string& schema_data, const mcap::StringMap& md, const std::string& start = "") {
  mcap::Writer w(p);
  uint16_t s = w.add_schema(schema_name, "jsonschema", schema_data);
  uint16_t c = w.add_channel(s, topic, "json", md);
  if (!start.empty()) w.add_metadata("mcakit", {{"start_time_ns", start}, {"part", "t"}});
  const std::string m = "{\"a\":1}";
  w.write(c, 0, 0, 0, m.data(), m.size());
  w.finish();
  return p;
}

// `mca check` on a part whose only module replays `file` (line 6 of the config).
void expect_replay_refused(const TempDir& d, const std::string& file, const std::string& topic, const std::string& why) {
  const std::string cfg = d / "replay.yaml";
  write_file(cfg, "loops: {servo: {period: 1ms}}\ngroups:\n  g:\n    loop: servo\n    modules:\n"
                  "      r: {type: replay.Mcap, params: {file: " + file + ", topic: " + topic + "}}\n");
  Result r = run_mca("check " + cfg);
  EXPECT_EQ(r.code, 1) << why << ": " << r.out;
  EXPECT_NE(r.out.find(cfg + ":6:"), std::string::npos) << why << ": " << r.out;
  EXPECT_NE(r.out.find(why), std::string::npos) << r.out;
}

// A part config in `d` that includes a copy of config/axis_part.yaml and says `record` on line 2.
std::string record_cfg(const TempDir& d, const std::string& record, const std::string& name = "rec.yaml") {
  const std::string inc = d / "axis_part.yaml";
  if (!fs::exists(inc)) fs::copy_file(fs::path(MCA_SOURCE_DIR) / "config/axis_part.yaml", inc);
  const std::string cfg = d / name;
  write_file(cfg, "include: " + inc + "\nrecord: " + record + "\n");
  return cfg;
}

Result run_part(const std::string& cfg, const std::string& more = "") {
  return run_mca("run " + cfg + " --sim-clock -d 20ms -q" + more);
}

}  // namespace

TEST(ReplayHostile, RecordingsThatAreNotWhatTheConfigSaysAreRefused) {
  TempDir d("replay");
  const std::string vec = vector_schema({"a"});
  expect_replay_refused(d, recording(d / "start.mcap", "/v", "mca.t.so", vec, {{"kind", "vector"}}, "soon"), "/v",
                        "the metadata's start_time_ns 'soon' is not a time in nanoseconds");
  const std::string image_schema =
      R"({"type":"object","properties":{"timestamp":{"type":"object"},"frame_id":{"type":"string"},)"
      R"("data":{"type":"string","contentEncoding":"base64"},"format":{"type":"string"}}})";
  expect_replay_refused(d,
                        recording(d / "image.mcap", "/blackboards/left", "foxglove.CompressedImage", image_schema,
                                  {{"kind", "blackboard"}}),
                        "/blackboards/left", "is a blackboard channel (foxglove.CompressedImage), not a vector");
  expect_replay_refused(d, recording(d / "image2.mcap", "/img", "foxglove.CompressedImage", image_schema, {}), "/img",
                        "its property 'timestamp' is of type \"object\", not a number");
  const std::string dup = R"({"type":"object","properties":{"a":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}})";
  expect_replay_refused(d, recording(d / "dup.mcap", "/v", "mca.t.so", dup, {{"kind", "vector"}}), "/v",
                        "its schema names 'a' twice");
  std::vector<std::string> many;
  for (int i = 0; i < 20000; ++i) many.push_back("e" + std::to_string(i));
  expect_replay_refused(d, recording(d / "many.mcap", "/v", "mca.t.so", vector_schema(many), {{"kind", "vector"}}), "/v",
                        "has 20000 elements, more than the 10000 a vector may have");
  const std::string fifo = d / "pipe.mcap";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  expect_replay_refused(d, fifo, "/v", "not a regular file (a FIFO)");
  // and the good one plays
  const std::string cfg = d / "ok.yaml";
  write_file(cfg, "loops: {servo: {period: 1ms}}\ngroups:\n  g:\n    loop: servo\n    modules:\n"
                  "      r: {type: replay.Mcap, params: {file: " + recording(d / "ok.mcap", "/v", "mca.t.so", vec,
                                                                            {{"kind", "vector"}}, "0") + ", topic: /v}}\n");
  Result ok = run_mca("check " + cfg);
  EXPECT_EQ(ok.code, 0) << ok.out;
}

// A record target that is one of the part's own input files is refused at load (mca check
// and mca run), with the record entry's file:line, and the file is left as it was.
TEST(RecordHostile, ThePartsOwnInputFilesAreNeverRecordedInto) {
  TempDir d("inputs");
  const std::string self = d / "self.yaml";
  const std::string cfg = record_cfg(d, "{file: " + self + "}", "self.yaml");
  const std::string before = read_file(cfg);
  for (const std::string& cmd : {"check " + cfg, "run " + cfg + " --sim-clock -d 20ms -q"}) {
    Result r = run_mca(cmd);
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find(cfg + ":2:"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("is the part's config file '" + cfg + "': recording into it would overwrite it"), std::string::npos)
        << r.out;
  }
  EXPECT_EQ(read_file(cfg), before);
  // the include, through ./
  const std::string inc_cfg = record_cfg(d, "{file: " + d.dir.string() + "/./axis_part.yaml}", "inc.yaml");
  const std::string inc_before = read_file(d / "axis_part.yaml");
  Result r = run_part(inc_cfg);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(inc_cfg + ":2:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("is the part's config file"), std::string::npos) << r.out;
  EXPECT_EQ(read_file(d / "axis_part.yaml"), inc_before);
  // --record naming the config itself
  const std::string fine = record_cfg(d, "{file: " + d / "fine.mcap" + "}", "fine.yaml");
  const std::string fine_before = read_file(fine);
  r = run_part(fine, " --record " + fine);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("--record " + fine + ": record file '" + fine + "' is the part's config file"), std::string::npos)
      << r.out;
  EXPECT_EQ(read_file(fine), fine_before);
  // a module's input file (replay.Mcap's recording), through a symlink
  const std::string rec = recording(d / "in.mcap", "/v", "mca.t.so", vector_schema({"a"}), {{"kind", "vector"}}, "0");
  const std::string rec_before = read_file(rec);
  fs::create_symlink(rec, d / "alias.mcap");
  const std::string rcfg = d / "replay_rec.yaml";
  write_file(rcfg, "loops: {servo: {period: 1ms}}\nrecord: {file: " + d / "alias.mcap" +
                       "}\ngroups:\n  g:\n    loop: servo\n    modules:\n"
                       "      r: {type: replay.Mcap, params: {file: " + rec + ", topic: /v}}\n");
  r = run_part(rcfg);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(rcfg + ":2:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("is the input file '" + rec + "' of g.r.file"), std::string::npos) << r.out;
  EXPECT_EQ(read_file(rec), rec_before);
}

// A FIFO or a directory as the target: refused at load, before anything is opened (a FIFO
// blocked the part in open() for good).
TEST(RecordHostile, NonRegularTargetsAreRefusedBeforeOpening) {
  TempDir d("targets");
  const std::string fifo = d / "pipe.mcap";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string cfg = record_cfg(d, "{file: " + fifo + "}");
  Result r = run_part(cfg);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(cfg + ":2:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("record file '" + fifo + "' is a FIFO"), std::string::npos) << r.out;
  r = run_part(record_cfg(d, "{file: " + d / "x.mcap" + "}", "other.yaml"), " --record " + fifo);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("--record " + fifo + ": record file '" + fifo + "' is a FIFO"), std::string::npos) << r.out;
  const std::string dcfg = record_cfg(d, d.dir.string(), "dir.yaml");  // the scalar form: `record: DIR`
  r = run_mca("check " + dcfg);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(dcfg + ":2:9: record file '" + d.dir.string() + "' is a directory"), std::string::npos) << r.out;
}

// Files that cannot be created or written: located at the record entry; a required
// recording ends with the documented exit code 5, another with 1.
TEST(RecordHostile, RecordErrorsCarryTheLocationAndRequiredExitsFive) {
  TempDir d("errors");
  struct Case {
    std::string file, why;
  };
  const std::vector<Case> cases = {
      {"/nonexistent-dir/x.mcap", "recording cannot start: cannot create '/nonexistent-dir/x.mcap': No such file"},
      {"/dev/full", "recording cannot start: cannot write '/dev/full': No space left on device"},
      {"/proc/x.mcap", "recording cannot start: cannot create '/proc/x.mcap'"},
  };
  int n = 0;
  for (const Case& c : cases) {
    for (bool required : {false, true}) {
      const std::string cfg = record_cfg(d, "{file: " + c.file + (required ? ", required: true}" : "}"),
                                         "e" + std::to_string(n++) + ".yaml");
      Result r = run_part(cfg);
      EXPECT_EQ(r.code, required ? 5 : 1) << c.file << ": " << r.out;
      EXPECT_NE(r.out.find(cfg + ":2:"), std::string::npos) << r.out;
      EXPECT_NE(r.out.find(c.why), std::string::npos) << r.out;
    }
  }
  // /proc holds kernel interfaces, never recorded into, even where it is writable (the
  // process's own name here: harmless should the refusal ever break)
  Result r = run_part(record_cfg(d, "{file: /proc/self/comm}", "sys.yaml"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot write '/proc/self/comm': it is in /proc or /sys"), std::string::npos) << r.out;
}
