// The SDK and plugin boundary as a plugin author meets it through the command line: module
// types that fail in their constructor or configure(), two libraries registering one type
// name, and the rule for relative paths. Every case must end in a clear error with exit 1,
// never in `terminate` (exit 134).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli_support.h"

namespace fs = std::filesystem;

namespace {

using mca::test::run;

const std::string kMca = MCA_TOOL;

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// A fresh directory with `config.yaml` (and whatever the test adds).
struct Dir {
  fs::path path;
  explicit Dir(const std::string& name) : path(fs::temp_directory_path() / ("mca_boundary_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() { fs::remove_all(path); }
  std::string write(const std::string& file, const std::string& text) const {
    std::ofstream(path / file) << text;
    return (path / file).string();
  }
};

std::string part_with(const std::string& plugins, const std::string& type) {
  return "part: t\nplugins: [" + plugins + "]\nloops: {main: {period: 10ms}}\ngroups:\n  g:\n    modules:\n      m: {type: " +
         type + "}\n";
}

}  // namespace

TEST(Boundary, ConstructorThatThrowsIsAConfigErrorNamingModuleTypeAndLine) {
  Dir d("ctor");
  for (const char* type : {"test.ParamTwice", "test.ElementTwice"}) {
    const std::string cfg = d.write("config.yaml", part_with(MCA_PLUGIN_THROWING, type));
    for (const std::string& cmd : {kMca + " check " + cfg, kMca + " run " + cfg + " --sim-clock --duration 10ms"}) {
      auto r = run(cmd);
      EXPECT_EQ(r.code, 1) << cmd << ": " << r.out;
      EXPECT_TRUE(has(r.out, "config.yaml:7:")) << r.out;  // the line of `m: {type: ...}`
      EXPECT_TRUE(has(r.out, "module 'g.m' (" + std::string(type) + ")")) << r.out;
      EXPECT_TRUE(has(r.out, "twice")) << r.out;
    }
  }
  // mca modules instantiates every type: the failing ones are reported, not fatal
  auto m = run(kMca + " modules --plugin " + std::string(MCA_PLUGIN_THROWING) + " test.ParamTwice");
  EXPECT_EQ(m.code, 1) << m.out;
  EXPECT_TRUE(has(m.out, "test.ParamTwice")) << m.out;
  EXPECT_TRUE(has(m.out, "parameter 'gain' twice")) << m.out;
}

TEST(Boundary, ConfigureThatThrowsNamesTheModule) {
  Dir d("configure");
  const std::string cfg = d.write("config.yaml", part_with(MCA_PLUGIN_THROWING, "test.ConfigureThrows"));
  auto r = run(kMca + " check " + cfg);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r.out, "module 'g.m' (test.ConfigureThrows)")) << r.out;
  EXPECT_TRUE(has(r.out, "no hardware on this bus")) << r.out;
}

TEST(Boundary, TwoLibrariesRegisteringOneTypeNameIsAnErrorNamingBoth) {
  Dir d("dup");
  const std::string cfg =
      d.write("config.yaml", part_with(std::string(MCA_PLUGIN_DUP_A) + ", " + MCA_PLUGIN_DUP_B, "test.Dup"));
  auto r = run(kMca + " check " + cfg);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r.out, "'test.Dup' is registered twice")) << r.out;
  EXPECT_TRUE(has(r.out, fs::path(MCA_PLUGIN_DUP_A).filename().string())) << r.out;
  EXPECT_TRUE(has(r.out, fs::path(MCA_PLUGIN_DUP_B).filename().string())) << r.out;
  EXPECT_TRUE(has(r.out, "config.yaml:2:")) << r.out;  // the plugins: line
  // one of them alone is fine
  auto one = run(kMca + " check " + d.write("one.yaml", part_with(MCA_PLUGIN_DUP_A, "test.Dup")));
  EXPECT_EQ(one.code, 0) << one.out;
}

// One rule: relative paths in a config file are taken against that file's directory -
// includes, plugins and module file parameters alike - wherever the command runs from.
TEST(Boundary, RelativePathsAreTakenAgainstTheConfigFile) {
  Dir d("paths");
  fs::create_directories(d.path / "sub");
  fs::copy_file(MCA_PLUGIN_DUP_A, d.path / "sub" / "libdup.so");
  d.write("sub/scene.yaml", "objects: []\n");
  d.write("sub/loops.yaml", "loops: {main: {period: 10ms}}\n");
  const std::string cfg = d.write("sub/config.yaml",
                                  "part: t\ninclude: loops.yaml\nplugins: [libdup.so]\ngroups:\n  g:\n    modules:\n"
                                  "      m: {type: test.Dup}\n"
                                  "      w: {type: control.Waypoints, params: {targets: \"1\"}}\n");
  // run from another directory: the relative names still resolve against sub/
  auto r = run("cd / && " + kMca + " check " + cfg);
  EXPECT_EQ(r.code, 0) << r.out;
  // a file parameter that does not exist is reported as the path it was resolved to
  const std::string bad = d.write("sub/bad.yaml",
                                  "part: t\nloops: {main: {period: 10ms}}\nblackboards: {plan: {type: grasp_plan}}\ngroups:\n  g:\n    modules:\n"
                                  "      m: {type: grasp.TactileVisualMatcher, params: {"
                                  "frames: nowhere/frames.yaml}}\n");
  auto b = run("cd / && " + kMca + " check " + bad);
  EXPECT_EQ(b.code, 1) << b.out;
  EXPECT_TRUE(has(b.out, (d.path / "sub" / "nowhere").string())) << b.out;
}

// A module library can also come from the command line, for run, check and graph alike.
TEST(Boundary, PluginsFromTheCommandLine) {
  Dir d("cliplugin");
  const std::string cfg = d.write("config.yaml", "part: t\nloops: {main: {period: 10ms}}\ngroups:\n  g:\n    modules:\n"
                                                 "      m: {type: test.Dup}\n");
  auto without = run(kMca + " check " + cfg);
  EXPECT_EQ(without.code, 1) << without.out;
  EXPECT_TRUE(has(without.out, "unknown module type 'test.Dup'")) << without.out;
  for (const std::string& cmd : {"check", "graph", "run --sim-clock --duration 20ms"}) {
    auto r = run(kMca + " " + cmd + " " + cfg + " --plugin " + MCA_PLUGIN_DUP_A);
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.out;
  }
  auto missing = run(kMca + " check " + cfg + " --plugin /nonexistent/libx.so");
  EXPECT_EQ(missing.code, 1) << missing.out;
  EXPECT_TRUE(has(missing.out, "--plugin /nonexistent/libx.so")) << missing.out;
}
