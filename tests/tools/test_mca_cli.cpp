// The command line as a user meets it: `mca` sub-commands and the part executable, their
// help, outputs and exit codes.
#include <gtest/gtest.h>

#include "cli_support.h"
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {

using mca::test::run;

const std::string kMca = MCA_TOOL;
const std::string kPart = MCA_AXIS_PART;

bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

}  // namespace

TEST(Cli, HelpEverywhere) {
  auto a = run(kMca + " --help");
  EXPECT_EQ(a.code, 0);
  for (const char* c : {"run CONFIG", "check CONFIG", "graph CONFIG", "modules"}) EXPECT_TRUE(has(a.out, c)) << a.out;
  for (const char* sub : {"run", "check", "graph", "modules"}) {
    auto r = run(kMca + " " + sub + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_TRUE(has(r.out, "Usage: mca")) << sub << ": " << r.out;
  }
  for (const std::string& exe : {std::string(MCA_GRASP_PART), std::string(MCA_DSACON_SIM)}) {
    auto h = run(exe + " --help");
    EXPECT_EQ(h.code, 0) << exe;
    EXPECT_TRUE(has(h.out, "Usage: ")) << exe << ": " << h.out;
  }
  EXPECT_EQ(run(std::string(MCA_DSACON_SIM) + " --fault sparks").code, 2);
  auto p = run(kPart + " --help");
  EXPECT_EQ(p.code, 0);
  EXPECT_TRUE(has(p.out, "--duration")) << p.out;
  EXPECT_TRUE(has(p.out, "config/axis_part.yaml).")) << p.out;
}

// --help and check of a part without vision modules load no OpenCV (the dynamic loader's own
// list of the files it opens, LD_DEBUG=files); a part with vision modules loads it on demand.
TEST(Cli, HelpAndCheckStartWithoutTheVisionStack) {
  auto help = run("LD_DEBUG=files " + kMca + " --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_TRUE(has(help.out, "Usage: mca COMMAND")) << help.out;
  EXPECT_TRUE(has(help.out, "file=libmcakit.so.0")) << "LD_DEBUG=files lists no loaded file:\n" << help.out;
  EXPECT_FALSE(has(help.out, "libopencv_core")) << help.out;
  auto axis = run("LD_DEBUG=files " + kMca + " check config/axis_part.yaml");
  EXPECT_EQ(axis.code, 0) << axis.out;
  EXPECT_TRUE(has(axis.out, "OK: part 'axis'")) << axis.out;
  EXPECT_TRUE(has(axis.out, "libmcakit_sim_axis.so.0")) << axis.out;
  EXPECT_FALSE(has(axis.out, "libopencv_core")) << axis.out;
  auto grasp = run("LD_DEBUG=files " + kMca + " check config/grasp_part.yaml");
  EXPECT_EQ(grasp.code, 0) << grasp.out;
  EXPECT_TRUE(has(grasp.out, "OK: part ")) << grasp.out;
  EXPECT_TRUE(has(grasp.out, "libopencv_core")) << grasp.out;
}

TEST(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run(kMca).code, 2);
  EXPECT_EQ(run(kMca + " frobnicate").code, 2);
  auto r = run(kMca + " run config/axis_part.yaml --duration 5");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.out, "has no unit")) << r.out;
  EXPECT_EQ(run(kMca + " run config/axis_part.yaml --duration 1s --cycles 4").code, 2);
  EXPECT_EQ(run(kMca + " run config/axis_part.yaml --bogus").code, 2);
}

TEST(Cli, CheckValidatesAndReportsErrorsWithLocation) {
  auto ok = run(kMca + " check config/axis_part.yaml");
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(has(ok.out, "OK: part 'axis': 2 loop(s), 3 group(s), 4 module(s), 6 edge(s) (1 cross-loop)")) << ok.out;
  fs::path bad = fs::temp_directory_path() / "mca_cli_bad.yaml";
  std::ofstream(bad) << "loops: {l: {period: 1ms}}\ngroups:\n  g:\n    modules:\n      p: {type: sim.Axis1D, params: {mass: -1}}\n";
  auto r = run(kMca + " check " + bad.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.out, bad.string() + ":5:")) << r.out;
  EXPECT_TRUE(has(r.out, "value -1 is below the minimum 1e-06 kg")) << r.out;
  auto s = run(kMca + " check config/axis_part.yaml --set axis.servo.plant.mass=x");
  EXPECT_EQ(s.code, 1);
  EXPECT_TRUE(has(s.out, "expects a finite number")) << s.out;
  fs::remove(bad);
}

TEST(Cli, RunOnSimClockWritesATraceAndSummary) {
  fs::path csv = fs::temp_directory_path() / "mca_cli_trace.csv";
  auto r = run(kMca + " run config/axis_part.yaml --sim-clock --duration 3s --set axis.servo.plant.mass=2"
                      " --trace " + csv.string() + " --probe axis.servo.plant.so.position --probe axis.trajectory.ci.target");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "summary (simulated clock)")) << r.out;
  EXPECT_TRUE(has(r.out, "tracking error RMS")) << r.out;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time_s,cycle,axis.servo.plant.so.position,axis.trajectory.ci.target");
  size_t rows = 0;
  double t = 0, cycle = 0, pos = 0;
  while (std::getline(in, line)) {
    ++rows;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    ss >> t >> cycle >> pos;
  }
  EXPECT_EQ(rows, 3000u);
  EXPECT_EQ(cycle, 2999.0);
  EXPECT_NEAR(t, 2.999, 1e-9);
  EXPECT_NEAR(pos, 0.5, 0.05) << "heavier axis still reaches the second waypoint";
  fs::remove(csv);
}

TEST(Cli, CyclesCountsTheFastestLoop) {
  auto r = run(kMca + " run config/axis_part.yaml --sim-clock --cycles 250");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "servo             1 ms       250")) << r.out;
  EXPECT_TRUE(has(r.out, "plan             50 ms         5")) << r.out;
}

TEST(Cli, GraphIsValidDotWithClustersAndMailboxes) {
  auto r = run(kMca + " graph config/axis_part.yaml");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "subgraph cluster_axis")) << r.out;
  EXPECT_TRUE(has(r.out, "subgraph cluster_axis_servo")) << r.out;
  EXPECT_TRUE(has(r.out, "label=\"axis (loop servo, 1 ms)\"")) << r.out;
  EXPECT_TRUE(has(r.out, "n_planner_waypoints -> n_axis_trajectory [label=\"co->ci: target (mailbox plan->servo)\", color=red")) << r.out;
  EXPECT_TRUE(has(r.out, "n_axis_servo_plant -> n_axis_servo_pid [label=\"so->si: position->measured, velocity->measured_rate\"")) << r.out;
  fs::path dot = fs::temp_directory_path() / "mca_cli.dot";
  ASSERT_EQ(run(kMca + " graph config/axis_part.yaml -o " + dot.string()).code, 0);
  auto svg = run("dot -Tsvg " + dot.string() + " -o /dev/null");
  EXPECT_EQ(svg.code, 0) << "Graphviz rejects the DOT: " << svg.out;
  fs::remove(dot);
}

TEST(Cli, ModulesListsTypesWithVectorsParametersAndBoards) {
  auto r = run(kMca + " modules");
  ASSERT_EQ(r.code, 0);
  EXPECT_TRUE(has(r.out, "sim.Axis1D - simulated 1-D axis")) << r.out;
  EXPECT_TRUE(has(r.out, "  so: position [m], velocity [m/s]")) << r.out;
  EXPECT_TRUE(has(r.out, "  param mass: double = 1 kg [1e-06, 1000000] (runtime) - moving mass")) << r.out;
  EXPECT_TRUE(has(r.out, "  param mode: enum = loop one of: loop, hold (runtime)")) << r.out;
  EXPECT_TRUE(has(r.out, "image - cv::Mat image")) << r.out;
  auto one = run(kMca + " modules control.Pid");
  EXPECT_EQ(one.code, 0);
  EXPECT_FALSE(has(one.out, "sim.Axis1D"));
  EXPECT_EQ(run(kMca + " modules control.Pdi").code, 1);
}
