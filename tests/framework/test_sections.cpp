// Config sections of libraries (mca/config_section.h), the node helper they parse with
// (mca/config_node.h) and the Part's extension slots: the core parses no feature's section,
// yet a registered one is read per file with its locations, checked after the build, listed
// in the unknown-key message, and refused when two libraries claim one key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "mca/config.h"
#include "mca/element.h"
#include "mca/registry.h"

using namespace mca;
namespace fs = std::filesystem;

namespace {

class SectionProbe : public Module {
 public:
  SoElement y{this, "y"};
};
MCA_REGISTER_MODULE(SectionProbe, "test.SectionProbe", "a module for the section tests")

// What the test section `probe:` keeps on a part.
struct ProbeSettings : PartExtension {
  std::vector<std::string> files;  // the files whose `probe:` was read, in order
  double gain = 0;
  long long count = 0;
  Duration every{0};
  SourceLocation gain_where;
  bool checked_after_build = false;
  bool built_when_checked = false;
};

ConfigSection probe_section() {
  ConfigSection s;
  s.key = "probe";
  s.library = "the section tests";
  s.parse = [](Part& part, const ConfigNode& v) {
    ProbeSettings& p = part.extension<ProbeSettings>();
    p.files.push_back(fs::path(v.file()).filename().string());
    v.expect_map("'probe'");
    v.check_keys({"gain", "count", "every", "fail_check"}, "'probe'");
    if (ConfigNode g = v["gain"]) {
      p.gain = g.number("probe.gain", 0, 10);
      p.gain_where = g.where();
    }
    if (ConfigNode c = v["count"]) p.count = c.integer("probe.count", 1, 100);
    if (ConfigNode e = v["every"]) p.every = e.duration("probe.every", std::chrono::milliseconds(1), std::chrono::seconds(1));
    if (ConfigNode f = v["fail_check"]) {
      if (f.boolean("probe.fail_check")) p.gain_where = f.where(), p.gain = -1;
    }
  };
  s.check = [](Part& part) {
    if (!part.find_extension<ProbeSettings>()) return;  // the part has no `probe:`
    ProbeSettings& p = part.extension<ProbeSettings>();
    p.checked_after_build = true;
    p.built_when_checked = part.built();
    if (p.gain < 0) throw ConfigError(p.gain_where, "probe: the check refused the built part");
  };
  return s;
}
MCA_REGISTER_CONFIG_SECTION(probe_section())

struct Files {
  fs::path dir = fs::temp_directory_path() / ("mca_sections_" + std::to_string(::getpid()));
  Files() { fs::create_directories(dir); }
  ~Files() { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

const char* kPart = R"(part: p
loops: {main: {period: 1ms}}
groups:
  g:
    modules:
      m: {type: test.SectionProbe}
)";

std::string error_of(const std::string& file) {
  try {
    load_part(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ConfigSections, ARegisteredSectionIsReadPerFileAndCheckedAfterTheBuild) {
  Files f;
  f.write("inc.yaml", "probe: {count: 3}\n");
  const std::string main = f.write("main.yaml", std::string("include: inc.yaml\n") + kPart + "probe:\n  gain: 2.5\n  every: 20ms\n");
  auto part = load_part(main);
  const ProbeSettings* p = part->find_extension<ProbeSettings>();
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->files, (std::vector<std::string>{"inc.yaml", "main.yaml"}));  // includes first
  EXPECT_DOUBLE_EQ(p->gain, 2.5);
  EXPECT_EQ(p->count, 3);
  EXPECT_EQ(p->every, std::chrono::milliseconds(20));
  EXPECT_EQ(p->gain_where.line, 9);
  EXPECT_EQ(p->gain_where.column, 9);
  EXPECT_TRUE(p->checked_after_build);
  EXPECT_TRUE(p->built_when_checked);
}

TEST(ConfigSections, APartWithoutTheSectionHasNoSlot) {
  Files f;
  auto part = load_part(f.write("main.yaml", kPart));
  EXPECT_EQ(part->find_extension<ProbeSettings>(), nullptr);
  ProbeSettings& made = part->extension<ProbeSettings>();
  EXPECT_EQ(&made, part->find_extension<ProbeSettings>());
  EXPECT_TRUE(made.files.empty());
}

TEST(ConfigSections, ErrorsOfASectionCarryItsLocation) {
  Files f;
  const std::string file = f.write("main.yaml", std::string(kPart) + "probe: {gain: 12}\n");
  EXPECT_EQ(error_of(file), file + ":7:15: probe.gain 12 is out of range (0..10)");
  const std::string typo = f.write("typo.yaml", std::string(kPart) + "probe: {gian: 1}\n");
  EXPECT_EQ(error_of(typo), typo + ":7:9: unknown key 'gian' in 'probe'; known: gain, count, every, fail_check");
  const std::string dur = f.write("dur.yaml", std::string(kPart) + "probe: {every: 5s}\n");
  EXPECT_EQ(error_of(dur), dur + ":7:16: probe.every 5 s is out of range (1 ms .. 1 s)");
  const std::string num = f.write("num.yaml", std::string(kPart) + "probe: {count: many}\n");
  EXPECT_NE(error_of(num).find(num + ":7:16: probe.count: "), std::string::npos) << error_of(num);
  const std::string check = f.write("check.yaml", std::string(kPart) + "probe: {fail_check: yes}\n");
  EXPECT_EQ(error_of(check), check + ":7:21: probe: the check refused the built part");
}

TEST(ConfigSections, TheUnknownKeyMessageListsTheRegisteredSections) {
  Files f;
  const std::string file = f.write("main.yaml", std::string(kPart) + "prbe: {}\n");
  const std::string e = error_of(file);
  EXPECT_NE(e.find(file + ":7:1: unknown key 'prbe' in the part config; known: part, include"), std::string::npos) << e;
  EXPECT_NE(e.find(", probe"), std::string::npos) << e;
}

// In a child process: the conflict stays in the registry and fails every later load.
TEST(ConfigSections, TwoLibrariesClaimingOneKeyIsAConflict) {
  EXPECT_EXIT(
      {
        const size_t before = Registry::instance().conflicts().size();
        ConfigSection again = probe_section();
        again.library = "another library";
        register_config_section(again);
        const bool one_more = Registry::instance().conflicts().size() == before + 1;
        const bool said = one_more && Registry::instance().conflicts().back() ==
                                          "config section 'probe' is registered twice: by the section tests and by "
                                          "another library; a top-level key has one parser";
        const bool first_stays = find_config_section("probe")->library == "the section tests";
        Files f;
        std::string e = error_of(f.write("main.yaml", kPart));
        const bool load_refused = e.find("config section 'probe' is registered twice") != std::string::npos;
        std::exit(one_more && said && first_stays && load_refused ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(ConfigNode, ReadersNameWhatWasExpected) {
  Files f;
  // A section sees only its own value; a list of one and a single value read alike.
  ConfigSection s;
  s.key = "nodes";
  s.library = "the node test";
  std::vector<std::string> seen;
  s.parse = [&seen](Part&, const ConfigNode& v) {
    for (const ConfigNode& i : v["list"].items()) seen.push_back(i.scalar("an item"));
    for (const ConfigNode& i : v["one"].items()) seen.push_back(i.scalar("an item"));
    seen.push_back(v["missing"] ? "present" : "absent");
    seen.push_back(v["map"].kind());
    seen.push_back(v["path"].path("nodes.path"));
    try {
      v["map"].scalar("nodes.map");
    } catch (const ConfigError& e) {
      seen.push_back(e.message());
    }
    try {
      v["list"].expect_map("nodes.list");
    } catch (const ConfigError& e) {
      seen.push_back(e.message());
    }
  };
  register_config_section(s);
  const std::string file =
      f.write("main.yaml", std::string(kPart) + "nodes: {list: [a, b], one: c, map: {k: 1}, path: sub/x.txt}\n");
  load_part(file);
  ASSERT_EQ(seen.size(), 8u);
  EXPECT_EQ(seen[0], "a");
  EXPECT_EQ(seen[1], "b");
  EXPECT_EQ(seen[2], "c");
  EXPECT_EQ(seen[3], "absent");
  EXPECT_EQ(seen[4], "a mapping");
  EXPECT_EQ(seen[5], (f.dir / "sub/x.txt").string());  // relative to the file that says it
  EXPECT_EQ(seen[6], "nodes.map must be a single value, got a mapping");
  EXPECT_EQ(seen[7], "nodes.list must be a mapping (key: value), got a list");
}

// A part is built from the registry the loader is given (LoadOptions::registry), not from
// the process-wide one: its module types, blackboard types and sections.
TEST(LoadOptions, APartIsBuiltFromTheRegistryItIsGiven) {
  Registry mine;
  mine.add_module(ModuleType{"test.OnlyMine", "a module type of one registry only",
                             [] { return std::unique_ptr<Module>(new SectionProbe()); }, "test_sections"});
  Files f;
  const std::string own = f.write("own.yaml", "loops: {main: {period: 1ms}}\ngroups: {g: {modules: {m: {type: test.OnlyMine}}}}\n");
  LoadOptions o;
  o.registry = &mine;
  auto part = load_part(own, o);
  EXPECT_EQ(&part->registry(), &mine);
  EXPECT_NE(part->find("g.m"), nullptr);
  // the process-wide registry does not know the type ...
  EXPECT_NE(error_of(own).find("unknown module type 'test.OnlyMine'"), std::string::npos) << error_of(own);
  // ... and the given one knows neither the global types nor the global sections
  const std::string global = f.write("global.yaml", std::string(kPart) + "probe: {gain: 1}\n");
  try {
    load_part(global, o);
    ADD_FAILURE() << "loaded a type the given registry does not have";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'probe'"), std::string::npos) << e.what();
  }
}
