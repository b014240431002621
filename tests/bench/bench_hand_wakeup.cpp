// Wake-up latency of the hand loop (5 ms, as in config/grasp_robot.yaml) with the robot's
// drivers running - two vision.Camera at 30 fps on a 33 ms vision loop, tactile.Dsacon32 at
// 200 frames/s and gripper.Wsg50 (updates every 10 ms, following a moving target) - against
// the same hand loop with no driver, in rounds of the same run whose order alternates
// (paired_ratio.h). The simulators (the WSG 50 and DSACON32 libraries, two loopback camera
// streams) run through every round, so both sides share the machine with them; only the
// drivers come and go. A probe module first in the hand loop records, in each cycle's sense
// phase, its wake-up: the time it runs minus the cycle's scheduled time, from the moment the
// drivers deliver (the connection and homing are not measured). Target: p99 <= 1.10x.
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "frame_stream.h"
#include "gripper/wsg50_sim.h"
#include "mca/config.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "mca/stats.h"
#include "paired_ratio.h"
#include "tactile/dsacon_sim.h"

using namespace mca;

namespace {

std::atomic<bool> g_armed{false};

// The hand loop's first module: its wake-up while armed, and the gripper's target (a slow
// sine, so the driver sends a new pre-position every few cycles).
class WakeProbe : public Module {
 public:
  SoElement opening{this, "opening", "mm", 60, "target opening for the gripper"};
  LatencyHistogram wakeup;
  void sense() override {
    if (g_armed.load(std::memory_order_relaxed)) wakeup.record((monotonic_now() - now()).count());
  }
  void control() override { opening.set(60 + 20 * std::sin(2 * M_PI * to_seconds(now()) / 2.0)); }
};

}  // namespace

MCA_REGISTER_MODULE(WakeProbe, "bench.WakeProbe", "wake-up latency of its loop (bench_hand_wakeup)");

namespace {

struct Robot {  // the simulators, up for the whole run
  gripper::Wsg50Simulator wsg{gripper::Wsg50SimConfig{}};
  tactile::Dsacon32Simulator dsacon{tactile::SimulatorConfig{}};
  bench::FrameStream left{640, 480, 30}, right{640, 480, 30};
  Robot() {
    wsg.start();
    dsacon.start();
  }
  ~Robot() {
    wsg.stop();
    dsacon.stop();
  }
};

std::string config(const Robot& r, bool drivers) {
  std::string y = "part: bench_hand\nloops:\n  hand: {period: 5ms, priority: 20}\n";
  if (drivers) {
    y += "  vision: {period: 33ms, priority: 10}\nblackboards:\n";
    for (const char* b : {"cam_left", "cam_right"}) y += std::string("  ") + b + ": {type: image, width: 640, height: 480, format: gray8}\n";
    y += "groups:\n  vision:\n    loop: vision\n    modules:\n";
    for (const auto& [name, s] : {std::pair<const char*, const bench::FrameStream*>{"cam_left", &r.left}, {"cam_right", &r.right}})
      y += std::string("      ") + name + ": {type: vision.Camera, blackboards: {image: " + name + "}, params: {kind: gstreamer, source: \"" +
           s->pipeline() + "\"}}\n";
  } else {
    y += "groups:\n";
  }
  y += "  hand:\n    loop: hand\n    modules:\n      probe: {type: bench.WakeProbe}\n";
  if (!drivers) return y;
  y += "      tactile: {type: tactile.Dsacon32, params: {address: \"" + r.dsacon.address() + "\", rate: 200, rle: true}}\n";
  y += "      gripper: {type: gripper.Wsg50, params: {address: \"" + r.wsg.address() + "\", safe_action: keep}}\n";
  y += "    edges:\n      - probe.so.opening -> gripper.ci.opening\n";
  return y;
}

// Waits until every driver delivers: both streams sending to a client, DSACON32 frames going
// out, the gripper homed. False after 30 s.
bool wait_for_drivers(Robot& r, Part& part) {
  const uint64_t l0 = r.left.sent(), r0 = r.right.sent(), d0 = r.dsacon.frames_sent();
  for (int i = 0; i < 3000; ++i) {
    const auto w = r.wsg.snapshot();
    if (r.left.sent() >= l0 + 10 && r.right.sent() >= r0 + 10 && r.dsacon.frames_sent() >= d0 + 100 && w.homed && w.commands >= 3)
      return true;
    part.run_for(std::chrono::milliseconds(10));
  }
  return false;
}

// One side of a round: `seconds` of the hand loop's wake-ups, with or without the drivers.
void run_side(Robot& r, bool drivers, bool realtime, double seconds, LatencyHistogram& out) {
  const std::string file = "/tmp/bench_hand_wakeup_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(file) << config(r, drivers);
  auto part = load_part(file);
  std::remove(file.c_str());
  part->request_realtime(realtime);
  part->start();
  if (drivers && !wait_for_drivers(r, *part)) {
    std::fprintf(stderr, "bench_hand_wakeup: the drivers did not connect to the simulators in 30 s\n");
    std::exit(1);
  }
  part->run_for(std::chrono::milliseconds(200));  // both sides: past the first cycles
  g_armed = true;
  part->run_for(std::chrono::duration_cast<Duration>(std::chrono::duration<double>(seconds)));
  g_armed = false;
  part->stop();
  out.merge(dynamic_cast<WakeProbe&>(part->get("hand.probe")).wakeup);
}

// --busy: a nice-19 spinning process on every CPU this process may use, in both
// configurations, so that no vCPU halts between cycles (on a VM a halted vCPU wakes when the
// host gets round to it, which swamps the wake-up tail and favours the side with more threads).
std::vector<pid_t> start_spinners() {
  std::vector<pid_t> pids;
  cpu_set_t allowed;
  sched_getaffinity(0, sizeof allowed, &allowed);
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &allowed)) continue;
    const pid_t pid = fork();
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      setpriority(PRIO_PROCESS, 0, 19);
      cpu_set_t one;
      CPU_ZERO(&one);
      CPU_SET(c, &one);
      sched_setaffinity(0, sizeof one, &one);
      for (volatile uint64_t n = 0;; n = n + 1) {
      }
    }
    if (pid > 0) pids.push_back(pid);
  }
  return pids;
}

void row(const char* name, const LatencyHistogram& h) {
  std::printf("%-36s %8llu %10.1f %10.1f %10.1f %10.1f\n", name, (unsigned long long)h.count(), h.quantile(0.5) / 1e3,
              h.quantile(0.99) / 1e3, h.quantile(0.999) / 1e3, double(h.max()) / 1e3);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 7;
  double seconds = 4;
  bool realtime = false, busy = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) rounds = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) seconds = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--realtime") == 0) realtime = true;
    else if (std::strcmp(argv[i], "--busy") == 0) busy = true;
    else {
      std::printf("Usage: bench_hand_wakeup [--rounds N (7)] [--seconds S per side and round (4)] [--realtime] [--busy]\n"
                  "Wake-up p99 of the 5 ms hand loop with two cameras at 30 fps, the DSACON32 and the WSG 50 drivers\n"
                  "running against their simulators, against the same loop with none (target 1.10x).\n"
                  "--realtime: the loops on SCHED_FIFO (hand 20, vision 10), as mca run --realtime.\n"
                  "--busy: a nice-19 spinning process per CPU on both sides, so that no vCPU halts between cycles.\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  if (rounds < 1 || seconds <= 0) return std::fprintf(stderr, "bench_hand_wakeup: bad arguments (see --help)\n"), 2;
  const std::vector<pid_t> spinners = busy ? start_spinners() : std::vector<pid_t>{};  // before any thread
  Robot robot;
  std::printf("hand loop 5 ms, %d rounds of %.1f s per side, %s, %s; wake-up = the probe's start - scheduled time\n", rounds, seconds,
              realtime ? "SCHED_FIFO asked" : "normal scheduling", busy ? "every CPU kept busy (nice 19)" : "CPUs idle between cycles");
  LatencyHistogram none, with;
  bench::PairedLine p50("hand wake-up p50, drivers / none", "us", std::nullopt);
  bench::PairedLine p99("hand wake-up p99, drivers / none", "us", 1.10);
  for (int r = 0; r < rounds; ++r) {
    std::fprintf(stderr, "round %d/%d\n", r + 1, rounds);
    LatencyHistogram n, w;
    if (r % 2 == 0) run_side(robot, false, realtime, seconds, n), run_side(robot, true, realtime, seconds, w);
    else run_side(robot, true, realtime, seconds, w), run_side(robot, false, realtime, seconds, n);
    none.merge(n), with.merge(w);
    p50.add(w.quantile(0.5) / 1e3, n.quantile(0.5) / 1e3);
    p99.add(w.quantile(0.99) / 1e3, n.quantile(0.99) / 1e3);
  }
  std::printf("%-36s %8s %10s %10s %10s %10s\n", "hand loop, all rounds", "cycles", "p50 us", "p99 us", "p99.9 us", "max us");
  row("no driver", none);
  row("2 cameras, DSACON32, WSG 50", with);
  const int missed = bench::print_paired({p50, p99});
  for (pid_t p : spinners) kill(p, SIGKILL), waitpid(p, nullptr, 0);
  return missed == 0 ? 0 : 1;
}
