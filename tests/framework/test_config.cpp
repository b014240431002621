// Loading parts from YAML: a good config end to end, and bad configurations, each with a
// message that names file, line, the key and what was expected or which names exist.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mca/config.h"
#include "mca/registry.h"
#include "mocks.h"

using namespace mca;
namespace fs = std::filesystem;

namespace {

class CfgImageWriter : public Module {
 public:
  BlackboardWriter<cv::Mat> out{this, "out"};
};
class CfgImageReader : public Module {
 public:
  BlackboardReader<cv::Mat> in{this, "in"};
};
// with data vectors, for ordering: a writer/reader with an input and an output
class CfgBoardWriterIo : public Module {
 public:
  BlackboardWriter<cv::Mat> out{this, "out"};
  SiElement x{this, "x"};
  SoElement y{this, "y"};
};
class CfgBoardReaderIo : public Module {
 public:
  BlackboardReader<cv::Mat> in{this, "in"};
  SiElement x{this, "x"};
  SoElement y{this, "y"};
};

struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() / ("mca_cfg_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::string write(const std::string& name, const std::string& text) {
    fs::path p = dir / name;
    std::ofstream(p) << text;
    return p.string();
  }
};

// Loads `yaml` and returns the error message ("" if it loaded).
std::string load_error(const std::string& yaml, std::vector<std::string> sets = {},
                       const std::vector<std::pair<std::string, std::string>>& extra = {}) {
  TempDir t;
  for (const auto& kv : extra) t.write(kv.first, kv.second);
  std::string f = t.write("part.yaml", yaml);
  try {
    LoadOptions o;
    o.sets = std::move(sets);
    load_part(f, o);
    return "";
  } catch (const ConfigError& e) {
    std::string m = e.what();
    // every diagnostic starts with the file (or the --set it came from)
    size_t cut = m.find(t.dir.string());
    if (cut != std::string::npos) m.replace(cut, t.dir.string().size() + 1, "");
    return m;
  }
}

const char* kGood = R"(part: demo
loops:
  fast: {period: 1ms}
groups:
  axis:
    loop: fast
    modules:
      plant: {type: sim.Axis1D, params: {mass: 2.0}}
      pid:   {type: control.Pid, params: {kp: 10}}
    edges:
      - plant.so -> pid.si
      - pid.co.output -> plant.ci.force
)";

}  // namespace

MCA_REGISTER_MODULE(CfgImageWriter, "test.ImageWriter", "writes an image blackboard")
MCA_REGISTER_MODULE(CfgImageReader, "test.ImageReader", "reads an image blackboard")
MCA_REGISTER_MODULE(CfgBoardWriterIo, "test.BoardWriterIo", "writes an image blackboard, has si.x and so.y")
MCA_REGISTER_MODULE(CfgBoardReaderIo, "test.BoardReaderIo", "reads an image blackboard, has si.x and so.y")

namespace {
std::vector<std::string> names(const std::vector<Module*>& ms) {
  std::vector<std::string> n;
  for (const Module* m : ms) n.push_back(m->name());
  return n;
}
}  // namespace

TEST(Config, BlackboardReadersRunAfterTheirWriterInTheSameLoop) {
  TempDir t;
  // readers declared before the writer, in a nested group too: the order puts the writer first
  auto part = load_part(t.write("p.yaml", R"(loops: {l: {period: 10ms}, other: {period: 20ms}}
blackboards:
  out: {type: image, width: 8, height: 8, format: gray8}
groups:
  g:
    loop: l
    modules:
      r1: {type: test.BoardReaderIo, blackboards: {in: out}}
      sub:
        modules:
          r2: {type: test.BoardReaderIo, blackboards: {in: out}}
      w: {type: test.BoardWriterIo}
  h:
    loop: other
    modules:
      r3: {type: test.BoardReaderIo, blackboards: {in: out}}
)"));
  const auto& g = static_cast<const Group&>(*part->find("g"));
  EXPECT_EQ(names(g.sense_order()), (std::vector<std::string>{"w", "r1", "sub"}));
  EXPECT_EQ(names(g.control_order()), (std::vector<std::string>{"w", "r1", "sub"}));
  // without the board, declaration order stands
  auto plain = load_part(t.write("q.yaml", R"(loops: {l: {period: 10ms}}
blackboards:
  out: {type: image, width: 8, height: 8, format: gray8}
  other: {type: image, width: 8, height: 8, format: gray8}
groups:
  g:
    loop: l
    modules:
      r1: {type: test.BoardReaderIo, blackboards: {in: other}}
      w: {type: test.BoardWriterIo}
)"));
  EXPECT_EQ(names(static_cast<const Group&>(*plain->find("g")).sense_order()), (std::vector<std::string>{"r1", "w"}));
}

TEST(Config, ABlackboardAgainstAnEdgeIsACycleWithItsPath) {
  std::string m = load_error(R"(loops: {l: {period: 10ms}}
blackboards:
  out: {type: image, width: 8, height: 8, format: gray8}
groups:
  g:
    loop: l
    modules:
      w: {type: test.BoardWriterIo}
      r: {type: test.BoardReaderIo, blackboards: {in: out}}
    edges:
      - r.so.y -> w.si.x
)");
  EXPECT_NE(m.find("cycle in the sense phase of group 'g'"), std::string::npos) << m;
  EXPECT_NE(m.find("blackboard 'out': g.w writes, g.r reads"), std::string::npos) << m;
  EXPECT_NE(m.find("r.so.y -> w.si.x"), std::string::npos) << m;
  // the same edge delayed by one cycle (CO -> SI is not ordered) is fine; so is a reader in another loop
  EXPECT_EQ(load_error(R"(loops: {l: {period: 10ms}, k: {period: 10ms}}
blackboards:
  out: {type: image, width: 8, height: 8, format: gray8}
groups:
  g:
    loop: l
    modules:
      w: {type: test.BoardWriterIo}
  h:
    loop: k
    modules:
      r: {type: test.BoardReaderIo, blackboards: {in: out}}
edges:
  - h.r.so.y -> g.w.si.x
)"), "");
}

TEST(Config, GoodConfigLoadsAndRuns) {
  TempDir t;
  auto part = load_part(t.write("p.yaml", kGood));
  EXPECT_EQ(part->name(), "demo");
  EXPECT_EQ(part->edges().size(), 2u);
  EXPECT_EQ(part->find("axis.plant")->type_name(), "sim.Axis1D");
  EXPECT_EQ(part->find("axis.plant")->find_parameter("mass")->value_text(), "2");
  part->use_sim_clock(true);
  part->start();
  part->run_for(std::chrono::milliseconds(10));
  EXPECT_EQ(part->loop("fast")->stats().cycles, 10u);
}

TEST(Config, SetOverridesParameters) {
  TempDir t;
  LoadOptions o;
  o.sets = {"axis.plant.mass=3.5", "axis.pid.kp=7"};
  auto part = load_part(t.write("p.yaml", kGood), o);
  EXPECT_EQ(part->find("axis.plant")->find_parameter("mass")->value_text(), "3.5");
  EXPECT_EQ(part->find("axis.pid")->find_parameter("kp")->value_text(), "7");
}

TEST(Config, PartLevelParamsSetIncludedModules) {
  TempDir t;
  t.write("base.yaml", kGood);
  auto part = load_part(t.write("p.yaml", "include: base.yaml\nparams: {axis.plant.mass: 4.5}\n"));
  EXPECT_EQ(part->find("axis.plant")->find_parameter("mass")->value_text(), "4.5");
  LoadOptions o;
  o.sets = {"axis.plant.mass=5.5"};  // --set comes last
  auto p2 = load_part((t.dir / "p.yaml").string(), o);
  EXPECT_EQ(p2->find("axis.plant")->find_parameter("mass")->value_text(), "5.5");
}

TEST(Config, IncludesMergeSectionsRelativeToTheFile) {
  TempDir t;
  fs::create_directories(t.dir / "sub");
  t.write("sub/loops.yaml", "loops:\n  fast: {period: 2ms}\n");
  std::string f = t.write("p.yaml", std::string("include: sub/loops.yaml\n") +
                                        "groups:\n  g:\n    modules:\n      c: {type: control.Pid}\n");
  auto part = load_part(f);
  ASSERT_NE(part->loop("fast"), nullptr);
  EXPECT_EQ(part->loop("fast")->config().period, std::chrono::milliseconds(2));
}

// LoadOptions::text: the main config given as text, named by `file` in messages; its includes
// are files, taken against the current directory (the directory of a bare name).
TEST(Config, TextConfigNamesItselfAndIncludesAgainstTheCurrentDirectory) {
  TempDir t;
  fs::create_directories(t.dir / "sub");
  t.write("sub/loops.yaml", "loops:\n  fast: {period: 2ms}\n");
  const fs::path cwd = fs::current_path();
  fs::current_path(t.dir);
  const std::string text = "include: sub/loops.yaml\ngroups:\n  g:\n    modules:\n      c: {type: control.Pid}\n";
  LoadOptions o;
  o.text = &text;
  std::unique_ptr<Part> part;
  EXPECT_NO_THROW(part = load_part("<yaml>", o));
  fs::current_path(cwd);
  ASSERT_NE(part, nullptr);
  EXPECT_EQ(part->loop("fast")->config().period, std::chrono::milliseconds(2));
  const std::string bad = "loops:\n  fast: {period: 2ms}\ngroups:\n  g:\n    modules:\n      c: {type: control.Nope}\n";
  o.text = &bad;
  try {
    load_part("<yaml>", o);
    ADD_FAILURE() << "an unknown type loads";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().file, "<yaml>");
    EXPECT_EQ(e.where().line, 6) << e.what();
  }
}

TEST(Config, BlackboardsBindByPortNameOrExplicitly) {
  TempDir t;
  auto part = load_part(t.write("p.yaml", R"(loops: {l: {period: 10ms}}
blackboards:
  out: {type: image, width: 320, height: 240, format: gray8}
groups:
  g:
    modules:
      w: {type: test.ImageWriter}
      r: {type: test.ImageReader, blackboards: {in: out}}
)"));
  auto& b = part->blackboard_as<cv::Mat>("out");
  EXPECT_EQ(b.writer, "g.w");
  EXPECT_EQ(b.readers, (std::vector<std::string>{"g.r"}));
  EXPECT_EQ(b.slot_count(), 4u);  // 1 reader + 1 tool + 2
  cv::Mat& m = b.begin_write();
  EXPECT_EQ(m.cols, 320);
  EXPECT_EQ(m.rows, 240);
  EXPECT_EQ(m.type(), CV_8UC1);
}

struct BadCase {
  const char* name;
  std::string yaml;
  std::vector<std::string> expect;  // substrings of the message
  std::vector<std::string> sets = {};
  std::vector<std::pair<std::string, std::string>> files = {};
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadConfig : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadConfig, FailsWithAnActionableMessage) {
  const BadCase& c = GetParam();
  std::string msg = load_error(c.yaml, c.sets, c.files);
  ASSERT_FALSE(msg.empty()) << c.name << ": the config loaded but must not";
  for (const auto& s : c.expect) EXPECT_NE(msg.find(s), std::string::npos) << c.name << ": '" << s << "' not in:\n" << msg;
}

static std::string with_groups(const std::string& groups) {
  return "loops:\n  fast: {period: 1ms}\n  slow: {period: 10ms}\ngroups:\n" + groups;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadConfig,
    ::testing::Values(
        BadCase{"yaml_syntax", "loops:\n  fast: {period: 1ms\ngroups: []\n", {"part.yaml:3:", "YAML syntax error"}},
        BadCase{"unknown_module_type",
                with_groups("  g:\n    loop: fast\n    modules:\n      m: {type: sim.Axis2D}\n"),
                {"part.yaml:8:", "unknown module type 'sim.Axis2D'", "known: ", "sim.Axis1D"}},
        BadCase{"unknown_element",
                with_groups("  g:\n    loop: fast\n    modules:\n      p: {type: sim.Axis1D}\n      c: {type: control.Pid}\n"
                            "    edges:\n      - p.so.posiiton -> c.si.measured\n"),
                {"part.yaml:11:", "unknown element 'posiiton' of g.p.so; known: position, velocity"}},
        BadCase{"size_mismatch",
                with_groups("  g:\n    loop: fast\n    modules:\n      p: {type: sim.Axis1D}\n      c: {type: control.Pid}\n"
                            "    edges:\n      - p.so -> c.co\n      - p.so -> c.ci[0]\n"),
                {"part.yaml:11:", "edge target 'c.co' is an output"}},
        BadCase{"size_mismatch_2",
                with_groups("  g:\n    loop: fast\n    modules:\n      p: {type: sim.Axis1D}\n      c: {type: control.Pid}\n"
                            "    edges:\n      - \"p.so -> c.ci[0]\"\n"),
                {"part.yaml:11:", "size mismatch", "selects 2 element(s)", "selects 1"}},
        BadCase{"duplicate_module",
                with_groups("  g:\n    loop: fast\n    modules:\n      p: {type: sim.Axis1D}\n      p: {type: control.Pid}\n"),
                {"part.yaml:9:", "duplicate module name 'p' in group 'g'", "first declared at", "part.yaml:8"}},
        BadCase{"cycle",
                with_groups("  g:\n    loop: fast\n    modules:\n      a: {type: control.Pid}\n      b: {type: control.Pid}\n"
                            "    edges:\n      - a.co -> b.ci\n      - b.co -> a.ci\n"),
                {"cycle in the control phase of group 'g'", "a.co -> b.ci -> b.co -> a.ci -> a"}},
        BadCase{"wrong_parameter_type",
                with_groups("  g:\n    loop: fast\n    modules:\n      p: {type: sim.Axis1D, params: {mass: heavy}}\n"),
                {"part.yaml:8:", "parameter 'mass' of module 'g.p' (sim.Axis1D)", "expects a finite number (double), got 'heavy'"}},
        BadCase{"out_of_bounds",
                with_groups("  g:\n    loop: fast\n    modules:\n      p: {type: sim.Axis1D, params: {substeps: 5000}}\n"),
                {"part.yaml:8:", "parameter 'substeps'", "value 5000 is above the maximum 1000"}},
        BadCase{"unknown_loop", with_groups("  g:\n    loop: fats\n    modules: {}\n"),
                {"part.yaml:6:", "unknown loop 'fats' for group 'g'; known: fast, slow"}},
        BadCase{"blackboard_type_mismatch",
                "loops: {l: {period: 10ms}}\nblackboards:\n  in: {type: doubles, size: 4}\ngroups:\n  g:\n    modules:\n"
                "      r: {type: test.ImageReader}\n",
                {"blackboard 'in' holds 'doubles' but port 'in' of module 'g.r' (test.ImageReader) expects 'image'"}},
        BadCase{"two_writers",
                "loops: {l: {period: 10ms}}\nblackboards:\n  out: {type: image}\ngroups:\n  g:\n    modules:\n"
                "      w1: {type: test.ImageWriter}\n      w2: {type: test.ImageWriter}\n",
                {"blackboard 'out' has two writers", "g.w1", "g.w2"}},
        BadCase{"missing_include", "include: [common.yaml, nothere.yaml]\nloops: {l: {period: 1ms}}\n",
                {"part.yaml:1:", "included file", "nothere.yaml' does not exist"},
                {},
                {{"common.yaml", "blackboards: {}\n"}}},
        BadCase{"unknown_module_key",
                with_groups("  g:\n    loop: fast\n    modules:\n      p: {type: sim.Axis1D, prams: {mass: 1}}\n"),
                {"part.yaml:8:", "unknown key 'prams' in module 'p'; known: type, params, blackboards"}},
        BadCase{"period_without_unit", "loops:\n  fast: {period: 5}\n",
                {"part.yaml:2:", "loop 'fast' period", "has no unit"}},
        BadCase{"unknown_parameter",
                with_groups("  g:\n    loop: fast\n    modules:\n      p: {type: sim.Axis1D, params: {weight: 1}}\n"),
                {"part.yaml:8:", "unknown parameter 'weight'", "known: mass, damping, stiffness, initial_position, substeps"}},
        BadCase{"endpoint_without_vector",
                with_groups("  g:\n    loop: fast\n    modules:\n      p: {type: sim.Axis1D}\n    edges:\n      - p.position -> p.ci\n"),
                {"part.yaml:10:", "bad edge endpoint 'p.position'", "vectors: si, so, ci, co"}},
        BadCase{"unknown_blackboard_type", "loops: {l: {period: 1ms}}\nblackboards:\n  img: {type: picture}\n",
                {"part.yaml:3:", "unknown blackboard type 'picture'", "known: ", "image"}},
        BadCase{"unbound_port", "loops: {l: {period: 1ms}}\ngroups:\n  g:\n    modules:\n      r: {type: test.ImageReader}\n",
                {"blackboard port 'in' of module 'g.r' (test.ImageReader) is not bound", "known boards: (none"}},
        BadCase{"element_written_twice",
                with_groups("  g:\n    loop: fast\n    modules:\n      a: {type: control.Pid}\n      b: {type: control.Pid}\n"
                            "      c: {type: control.Pid}\n    edges:\n      - a.co.output -> c.ci.setpoint\n"
                            "      - b.co.output -> c.ci.setpoint\n"),
                {"part.yaml:13:", "element 'g.c.ci.setpoint' is written by two edges", "part.yaml:12"}},
        BadCase{"set_unknown_module", kGood, {"--set axis.plnt.mass=2", "unknown module 'plnt' in group 'axis'; known: plant, pid"},
                {"axis.plnt.mass=2"}},
        BadCase{"empty_file", "", {"part.yaml:1:1", "the file is empty"}},
        BadCase{"unknown_top_level_key", "loops: {l: {period: 1ms}}\ngropus: {}\n",
                {"part.yaml:2:", "unknown key 'gropus' in the part config; known: part, include"}},
        BadCase{"part_params_unknown", std::string(kGood) + "params: {axis.plant.weight: 3}\n",
                {"part.yaml:13:", "unknown parameter 'weight' of module 'axis.plant' (sim.Axis1D)"}},
        BadCase{"include_cycle", "include: a.yaml\n", {"include cycle"}, {}, {{"a.yaml", "include: part.yaml\n"}}},
        BadCase{"input_as_source",
                with_groups("  g:\n    loop: fast\n    modules:\n      a: {type: control.Pid}\n      b: {type: control.Pid}\n"
                            "    edges:\n      - a.si -> b.si\n"),
                {"part.yaml:11:", "edge source 'a.si' is an input"}},
        BadCase{"unknown_module_in_edge",
                with_groups("  g:\n    loop: fast\n    modules:\n      a: {type: control.Pid}\n    edges:\n      - x.so -> a.si\n"),
                {"part.yaml:10:", "unknown module 'x' in group 'g'; known: a"}},
        BadCase{"reserved_name", with_groups("  g:\n    loop: fast\n    modules:\n      so: {type: control.Pid}\n"),
                {"part.yaml:8:", "module name 'so' is reserved"}},
        BadCase{"configure_failure",
                with_groups("  g:\n    loop: fast\n    modules:\n      w: {type: control.Waypoints, params: {targets: \"1, x\"}}\n"),
                {"module 'g.w' (control.Waypoints)", "'x' is not a number"}},
        BadCase{"image_option_typo", "loops: {l: {period: 1ms}}\nblackboards:\n  img: {type: image, widht: 10}\n",
                {"part.yaml:3:", "unknown option 'widht' for blackboard 'img'; known: type, width, height, format"}},
        BadCase{"group_needs_loop", with_groups("  g:\n    modules: {}\n"),
                {"part.yaml:5:", "group 'g' needs a 'loop' (the part has several loops)"}}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });
