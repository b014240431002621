// Real-clock tests: overrun detection and skipping, fault after consecutive overruns,
// threads exchanging data through mailboxes and blackboards, stopping a loop with a long
// period at once, signals only for the waiting thread, and a part executable stopped with
// SIGINT/SIGTERM/SIGHUP at any moment.
#include <gtest/gtest.h>
#include <signal.h>
#include <sched.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <linux/capability.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "mca/part.h"
#include "mocks.h"

using namespace mca;
using namespace mca::test;
using std::chrono::milliseconds;

namespace {
class Slow : public Module {
 public:
  Parameter<double> busy_ms{this, "busy_ms", 3.0, ParamInfo().runtime()};
  std::atomic<uint64_t> senses{0};  // read by the test while the loop runs
  void sense() override {
    // burn CPU rather than sleep: a slow computation, not a blocked one
    TimePoint end = monotonic_now() + Duration(int64_t(busy_ms() * 1e6));
    while (monotonic_now() < end) {
    }
    senses.fetch_add(1, std::memory_order_relaxed);
  }
};
}  // namespace

TEST(RealClock, OverrunsAreCountedWithLatenessAndMissedPeriodsSkipped) {
  Part part("t");
  part.add_loop("l", LoopConfig{milliseconds(1)});
  Slow& slow = part.add_group("g", "l").add<Slow>("slow");
  const auto t0 = std::chrono::steady_clock::now();
  part.start();
  // at least 200 ms and 12 cycles (a loaded machine gives the loop less of a CPU)
  part.run_for(milliseconds(200));
  while (slow.senses.load() < 12 && std::chrono::steady_clock::now() < t0 + std::chrono::seconds(30)) part.run_for(milliseconds(50));
  part.stop();
  const double elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const LoopStats& s = part.loop("l")->stats();
  ASSERT_GT(s.cycles, 10u);
  EXPECT_GE(s.overruns, s.cycles - 2) << "a 3 ms cycle in a 1 ms loop overruns every time";
  EXPECT_GE(s.max_lateness_ns, 1500000) << "each overrun ends about 2 ms after the next period began";
  EXPECT_GE(s.missed_periods, 2 * s.overruns - 2) << "missed periods are skipped, not caught up";
  EXPECT_LE(double(s.cycles), elapsed_ms / 3 + 2) << "no burst catch-up: at most one 3 ms cycle per 3 ms";
  EXPECT_FALSE(part.any_loop_faulted());
}

TEST(RealClock, LoopFaultsAfterConsecutiveOverruns) {
  Part part("t");
  LoopConfig c{milliseconds(1)};
  c.max_consecutive_overruns = 5;
  part.add_loop("l", c);
  part.add_group("g", "l").add<Slow>("slow");
  part.start();
  bool ok = part.run_until_signal(std::chrono::seconds(5));
  part.stop();
  EXPECT_FALSE(ok);
  EXPECT_TRUE(part.any_loop_faulted());
  EXPECT_EQ(part.loop("l")->stats().consecutive_overruns, 5u);
  std::ostringstream out;
  part.print_summary(out);
  EXPECT_NE(out.str().find("FAULTED"), std::string::npos);
}

namespace {
// Records the scheduled time of every cycle it runs in.
class Stamps : public Module {
 public:
  void configure() override { at.reserve(100000); }
  void sense() override {
    if (at.size() < at.capacity()) at.push_back(now());
  }
  std::vector<TimePoint> at;
};
}  // namespace

// Every period is accounted for - run, or counted as missed after an overrun - and every
// wake-up is measured, however loaded the machine is (no assertion on how punctual it was).
TEST(RealClock, EveryPeriodIsRunOrCountedMissedAndWakeupsAreMeasured) {
  Part part("t");
  const Duration period = milliseconds(2);
  part.add_loop("l", LoopConfig{period});
  auto& st = part.add_group("g", "l").add<Stamps>("s");
  part.start();
  part.run_for(milliseconds(300));
  part.stop();
  const LoopStats& s = part.loop("l")->stats();
  ASSERT_GE(st.at.size(), 2u);
  EXPECT_EQ(st.at.size(), s.cycles);
  EXPECT_EQ(s.wakeup.count(), s.cycles);
  EXPECT_GT(s.wakeup.max(), 0);
  uint64_t skipped = 0;
  for (size_t i = 1; i < st.at.size(); ++i) {
    const Duration d = st.at[i] - st.at[i - 1];
    ASSERT_GT(d.count(), 0);
    ASSERT_EQ(d.count() % period.count(), 0) << "cycle " << i << " is not on the period grid";
    skipped += uint64_t(d / period) - 1;
  }
  // periods skipped between the cycles, plus at most those skipped after the last one
  EXPECT_LE(skipped, s.missed_periods);
  EXPECT_EQ(skipped > 0 || s.missed_periods > 0, s.overruns > 0);
}

namespace {
class WhereAmI : public Module {
 public:
  std::atomic<int> cpu{-1};
  void sense() override { cpu.store(sched_getcpu()); }
};
}  // namespace

TEST(RealClock, LoopIsPinnedToItsCpu) {
  const int last = int(std::thread::hardware_concurrency()) - 1;
  Part part("t");
  LoopConfig c{milliseconds(2)};
  c.cpu = last;
  part.add_loop("l", c);
  auto& w = part.add_group("g", "l").add<WhereAmI>("w");
  part.start();
  part.run_for(milliseconds(100));
  part.stop();
  EXPECT_EQ(w.cpu.load(), last);
  EXPECT_TRUE(part.rt_warning().empty()) << part.rt_warning();
}

// A part's helper threads (live server, recorder, DDS publishing) leave a pinned loop its CPU.
TEST(RealClock, HelperThreadsKeepOffThePinnedLoopsCpu) {
  cpu_set_t mine;
  ASSERT_EQ(sched_getaffinity(0, sizeof mine, &mine), 0);
  int last = -1;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &mine)) last = c;
  Part part("t");
  LoopConfig c{milliseconds(2)};
  c.cpu = last;
  part.add_loop("l", c);
  part.add_group("g", "l").add<WhereAmI>("w");
  part.build();
  std::string left;
  cpu_set_t after;
  std::thread([&] {
    left = part.keep_thread_off_loop_cpus();
    sched_getaffinity(0, sizeof after, &after);
  }).join();
  if (CPU_COUNT(&mine) > 1) {
    EXPECT_FALSE(CPU_ISSET(last, &after)) << "the helper thread may still run on the loop's CPU " << last;
    EXPECT_EQ(CPU_COUNT(&after), CPU_COUNT(&mine) - 1);
    EXPECT_FALSE(left.empty());
    std::stringstream list(left);  // "0,1,..." the CPUs it kept
    int kept = 0;
    for (std::string cpu; std::getline(list, cpu, ',');) {
      EXPECT_NE(std::stoi(cpu), last) << left;
      EXPECT_TRUE(CPU_ISSET(std::stoi(cpu), &after)) << left;
      ++kept;
    }
    EXPECT_EQ(kept, CPU_COUNT(&after)) << left;
  } else {  // one CPU: nowhere else to go, the thread keeps it
    EXPECT_TRUE(CPU_ISSET(last, &after));
    EXPECT_EQ(left, "");
  }
  // no loop pinned: nothing changes
  Part free_part("u");
  free_part.add_loop("l", LoopConfig{milliseconds(2)});
  free_part.add_group("g", "l").add<WhereAmI>("w");
  free_part.build();
  std::thread([&] {
    left = free_part.keep_thread_off_loop_cpus();
    sched_getaffinity(0, sizeof after, &after);
  }).join();
  EXPECT_EQ(left, "");
  EXPECT_TRUE(CPU_EQUAL(&after, &mine));
}

TEST(RealClock, ThreadsExchangeThroughMailboxesAndBlackboards) {
  Part part("t");
  part.add_loop("fast", LoopConfig{milliseconds(1)});
  part.add_loop("slow", LoopConfig{milliseconds(7)});
  part.add_group("p", "fast").add<Counter>("c");
  auto& rec = part.add_group("q", "slow").add<Recorder>("r");
  part.connect("p.c.so", "q.r.si");
  part.start();
  part.run_for(milliseconds(300));
  part.stop();
  ASSERT_GT(rec.si_values.size(), 20u);
  double prev = -1;
  for (const auto& v : rec.si_values) {
    EXPECT_GE(v[0], prev) << "values arrive whole and in order";
    EXPECT_EQ(v[0], double(int64_t(v[0]))) << "never a torn value";
    prev = v[0];
  }
  EXPECT_GT(prev, 100.0);
}

// Stopping does not wait for the period: a 30 s loop stops within milliseconds.
TEST(RealClock, StopDoesNotWaitForALongPeriod) {
  Part part("t");
  part.add_loop("slow", LoopConfig{std::chrono::seconds(30)});
  auto& st = part.add_group("g", "slow").add<Stamps>("s");
  part.start();
  part.run_for(milliseconds(20));
  const TimePoint t0 = monotonic_now();
  part.stop();
  const double took_ms = to_seconds(monotonic_now() - t0) * 1e3;
  std::cout << "[ figures  ] stop of a 30 s loop took " << took_ms << " ms\n";
  EXPECT_LT(took_ms, 2000.0) << "not the rest of the 30 s period";
  EXPECT_EQ(st.at.size(), 0u) << "and no cycle ran early";
  // and it starts and stops again
  part.start();
  part.stop();
}

namespace {
// Records whether a thread it starts (like a driver's I/O thread) has the stop signals blocked.
class StartsAThread : public Module {
 public:
  std::atomic<int> blocked{-1};
  void start() override {
    std::thread([this] {
      sigset_t cur;
      pthread_sigmask(SIG_SETMASK, nullptr, &cur);
      blocked = sigismember(&cur, SIGINT) && sigismember(&cur, SIGTERM) && sigismember(&cur, SIGHUP);
    }).join();
  }
};
class LoopMask : public Module {
 public:
  std::atomic<int> blocked{-1};
  void sense() override {
    sigset_t cur;
    pthread_sigmask(SIG_SETMASK, nullptr, &cur);
    blocked = sigismember(&cur, SIGINT) && sigismember(&cur, SIGTERM) && sigismember(&cur, SIGHUP);
  }
};
}  // namespace

TEST(RealClock, ThreadsOfModulesAndLoopsNeverTakeTheStopSignals) {
  Part part("t");
  part.add_loop("l", LoopConfig{milliseconds(2)});
  auto& g = part.add_group("g", "l");
  auto& io = g.add<StartsAThread>("io");
  auto& lm = g.add<LoopMask>("lm");
  part.start();
  part.run_for(milliseconds(50));
  part.stop();
  EXPECT_EQ(io.blocked.load(), 1) << "a thread a module starts in start() has SIGINT/SIGTERM/SIGHUP blocked";
  EXPECT_EQ(lm.blocked.load(), 1) << "so has the loop's thread";
}

TEST(RealClock, SigHupStopsLikeSigTerm) {
  Part part("t");
  part.add_loop("l", LoopConfig{milliseconds(2)});
  part.add_group("g", "l").add<Counter>("c");
  part.start();
  kill(getpid(), SIGHUP);  // blocked since start(): pending until run_until_signal takes it
  int sig = 0;
  EXPECT_TRUE(part.run_until_signal(std::chrono::seconds(60), &sig));
  part.stop();
  EXPECT_EQ(sig, SIGHUP);
}

namespace {
class RealIo : public Module {
 public:
  bool needs_real_time_io() const override { return true; }
};
}  // namespace

TEST(SimClock, AModuleThatNeedsRealIoIsReportedAtStart) {
  for (bool sim : {true, false}) {
    Part part("t");
    part.add_loop("l", LoopConfig{milliseconds(2)});
    part.add_group("g", "l").add<RealIo>("drv");
    part.use_sim_clock(sim);
    part.start();
    part.run_for(milliseconds(10));
    part.stop();
    if (sim) {
      EXPECT_NE(part.rt_warning().find("module 'g.drv'"), std::string::npos) << part.rt_warning();
      EXPECT_NE(part.rt_warning().find("real-time I/O"), std::string::npos) << part.rt_warning();
    } else {
      EXPECT_EQ(part.rt_warning().find("real-time I/O"), std::string::npos) << part.rt_warning();
    }
  }
}

TEST(Blackboard, ManyReaderThreadsAlwaysSeeCompleteVersions) {
  struct Frame {
    uint64_t a[64];
  };
  Blackboard<Frame> bb("frames");
  bb.allocate(4);
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> reads{0}, torn{0}, backwards{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < 3; ++r)
    readers.emplace_back([&] {
      uint64_t last = 0;
      for (;;) {
        // one more read after the writer finished: on a loaded machine a reader may get its
        // first time slice only then, and it must still see a complete version
        const bool last_round = stop.load();
        auto v = bb.read();
        if (v) {
          for (int i = 1; i < 64; ++i)
            if (v->a[i] != v->a[0]) ++torn;
          if (v.sequence() < last) ++backwards;
          if (v->a[0] + 1 != v.sequence()) ++torn;
          last = v.sequence();
          ++reads;
        }
        if (last_round) break;
      }
    });
  for (uint64_t k = 0; k < 200000; ++k) {
    Frame& f = bb.begin_write();
    for (auto& x : f.a) x = k;
    bb.commit(TimePoint(int64_t(k)));
  }
  stop.store(true);
  for (auto& t : readers) t.join();
  EXPECT_GT(reads.load(), 0u);
  EXPECT_EQ(torn.load(), 0u);
  EXPECT_EQ(backwards.load(), 0u);
  EXPECT_EQ(bb.dropped_writes(), 0u) << "with readers + 2 slots the writer always finds a free one";
  EXPECT_EQ(bb.sequence(), 200000u);
}

TEST(Blackboard, ReadIsZeroCopyAndPinsTheSlot) {
  Blackboard<cv::Mat> bb("img", [](cv::Mat& m) { m.create(480, 640, CV_8UC1); });
  bb.allocate(1);
  EXPECT_FALSE(bb.read().valid());
  cv::Mat& w = bb.begin_write();
  const uchar* buffer = w.data;
  w.setTo(7);
  bb.commit(TimePoint(5));
  auto r = bb.read();
  ASSERT_TRUE(r.valid());
  EXPECT_EQ(r->data, buffer) << "the reader sees the writer's buffer, no copy";
  EXPECT_EQ(r.timestamp(), TimePoint(5));
  // while r pins its slot, the next writes go elsewhere and never touch it
  for (int k = 0; k < 10; ++k) {
    cv::Mat& w2 = bb.begin_write();
    EXPECT_NE(w2.data, buffer);
    w2.setTo(100 + k);
    bb.commit(TimePoint(10 + k));
  }
  EXPECT_EQ(r->at<uchar>(0, 0), 7);
  r.release();
  auto newest = bb.read();
  EXPECT_EQ(newest->at<uchar>(0, 0), 109);
  EXPECT_EQ(newest.sequence(), 11u);
}

#ifdef MCA_AXIS_PART
namespace {
struct Child {
  int status = 0;
  std::string out, err;
};
// Runs the axis part with `args`; sends `sig` after `after` (0 = none); optionally as nobody.
// Takes real-time scheduling away from this process: RLIMIT_RTPRIO 0 and, for root, no
// CAP_SYS_NICE (which would override the limit). The process keeps its user and files.
bool drop_realtime_privileges() {
  rlimit rl{0, 0};
  if (setrlimit(RLIMIT_RTPRIO, &rl) != 0) return false;
  // root regains its capabilities at exec from the bounding set: drop it there first
  if (prctl(PR_CAPBSET_READ, CAP_SYS_NICE, 0, 0, 0) == 1 && prctl(PR_CAPBSET_DROP, CAP_SYS_NICE, 0, 0, 0) != 0) return false;
  __user_cap_header_struct h{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct d[2] = {};
  if (syscall(SYS_capget, &h, d) != 0) return false;
  const int bit = CAP_SYS_NICE;
  d[bit / 32].effective &= ~(1u << (bit % 32));
  d[bit / 32].permitted &= ~(1u << (bit % 32));
  d[bit / 32].inheritable &= ~(1u << (bit % 32));
  return syscall(SYS_capset, &h, d) == 0;
}

// Runs the axis part with `args`. With `sig`, waits for the readiness line "mca: running" on
// stderr (never a fixed delay), then sends it; with `second`, waits for the "stopping" line and
// sends `second` too. `pending` is a signal raised and blocked in the child before exec: it is
// there from the first instruction of the part. Optionally as nobody (no real-time rights).
Child run_part(std::vector<std::string> args, int sig, bool unprivileged = false, int second = 0, int pending = 0) {
  int out[2], err[2];
  EXPECT_EQ(pipe(out), 0);
  EXPECT_EQ(pipe(err), 0);
  pid_t pid = fork();
  if (pid == 0) {
    dup2(out[1], 1);
    dup2(err[1], 2);
    close(out[0]);
    close(err[0]);
    if (unprivileged && !drop_realtime_privileges()) _exit(126);
    if (pending) {
      sigset_t set;
      sigemptyset(&set);
      sigaddset(&set, pending);
      sigprocmask(SIG_BLOCK, &set, nullptr);
      raise(pending);  // pending, and pending signals survive execve
    }
    std::vector<char*> argv{const_cast<char*>(MCA_AXIS_PART)};
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(MCA_AXIS_PART, argv.data());
    _exit(127);
  }
  close(out[1]);
  close(err[1]);
  Child c;
  // read both pipes as the child writes them; send the signals when their lines appear
  int step = sig ? 0 : 2;  // 0: waiting for "mca: running", 1: for "stopping", 2: done
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  int open_fds = 2;
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) break;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n <= 0) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
        continue;
      }
      (i == 0 ? c.out : c.err).append(buf, size_t(n));
    }
    if (step == 0 && c.err.find("mca: running\n") != std::string::npos) {
      kill(pid, sig);
      step = second ? 1 : 2;
    }
    if (step == 1 && c.err.find(": stopping\n") != std::string::npos) {
      kill(pid, second);
      step = 2;
    }
  }
  waitpid(pid, &c.status, 0);
  return c;
}
}  // namespace

class StopSignal : public ::testing::TestWithParam<int> {};

TEST_P(StopSignal, PartExecutableStopsCleanlyWithSummary) {
  Child c = run_part({MCA_SOURCE_DIR "/config/axis_part.yaml"}, GetParam());
  ASSERT_TRUE(WIFEXITED(c.status)) << "killed by signal " << WTERMSIG(c.status);
  EXPECT_EQ(WEXITSTATUS(c.status), 0) << c.err;
  EXPECT_NE(c.out.find("=== part 'axis' summary (real clock) ==="), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("servo"), std::string::npos);
  EXPECT_NE(c.out.find("tracking error RMS"), std::string::npos);
}

// A second signal while the part shuts down does not cut the summary.
TEST_P(StopSignal, SecondSignalDuringShutdownKeepsTheSummary) {
  Child c = run_part({MCA_SOURCE_DIR "/config/axis_part.yaml"}, GetParam(), false, GetParam());
  ASSERT_TRUE(WIFEXITED(c.status)) << "killed by signal " << WTERMSIG(c.status);
  EXPECT_EQ(WEXITSTATUS(c.status), 0) << c.err;
  EXPECT_NE(c.err.find("stopping"), std::string::npos) << c.err;
  EXPECT_NE(c.out.find("=== part 'axis' summary (real clock) ==="), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("tracking error RMS"), std::string::npos);
}

// A signal that comes before the part runs (here: already pending at exec, so during the
// loading of the config and the plugins) ends it cleanly with 128 + signal and a line saying so.
TEST_P(StopSignal, SignalBeforeStartingEndsItCleanly) {
  const int sig = GetParam();
  Child c = run_part({MCA_SOURCE_DIR "/config/axis_part.yaml", "--duration", "30s"}, 0, false, 0, sig);
  ASSERT_TRUE(WIFEXITED(c.status)) << "killed by signal " << WTERMSIG(c.status);
  EXPECT_EQ(WEXITSTATUS(c.status), 128 + sig) << c.err;
  EXPECT_NE(c.err.find("interrupted (SIG"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find(") before starting"), std::string::npos) << c.err;
  EXPECT_EQ(c.err.find("mca: running"), std::string::npos) << c.err;
}

INSTANTIATE_TEST_SUITE_P(Signals, StopSignal, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string(i.param == SIGINT ? "SIGINT" : i.param == SIGTERM ? "SIGTERM" : "SIGHUP");
                         });

// A module fault ends the run with a line saying so and exit code 4; the fault itself is
// printed (by the waiting thread, not the loop's).
TEST(PartExecutable, ModuleFaultEndsWithALineAndExitCodeFour) {
  const std::string cfg = testing::TempDir() + "mca_faulting_" + std::to_string(getpid()) + ".yaml";
  {
    std::ofstream f(cfg);
    f << "part: faulting\nloops:\n  l: {period: 2ms}\ngroups:\n  g:\n    modules:\n"
         "      bad: {type: test.ThrowsInSense}\n";
  }
  Child c = run_part({cfg, "--plugin", MCA_FAULTING_PLUGIN, "--duration", "200ms"}, 0);
  std::remove(cfg.c_str());
  ASSERT_TRUE(WIFEXITED(c.status)) << "killed by signal " << WTERMSIG(c.status);
  EXPECT_EQ(WEXITSTATUS(c.status), 4) << c.err;
  EXPECT_NE(c.err.find("mca: module fault #1 in g.bad.sense() [test.ThrowsInSense]: the sensor is on fire"), std::string::npos) << c.err;
  const std::string last = "1 module faulted: g.bad (";
  ASSERT_NE(c.err.rfind(last), std::string::npos) << c.err;
  EXPECT_EQ(c.err.find('\n', c.err.rfind(last)), c.err.size() - 1) << "the last line: " << c.err;
  EXPECT_NE(c.out.find("last fault: the sensor is on fire"), std::string::npos) << c.out;
}

TEST(PartExecutable, SaysOnceWhenRealTimeIsNotPermitted) {
  // Without CAP_SYS_NICE and with RLIMIT_RTPRIO 0 a process may not use SCHED_FIFO.
  Child c = run_part({MCA_SOURCE_DIR "/config/axis_part.yaml", "--realtime", "--duration", "300ms"}, 0, true);
  ASSERT_TRUE(WIFEXITED(c.status));
  ASSERT_NE(WEXITSTATUS(c.status), 126) << "could not drop the real-time privileges";
  EXPECT_EQ(WEXITSTATUS(c.status), 0) << c.err;
  size_t first = c.err.find("warning:");
  ASSERT_NE(first, std::string::npos) << "no warning on stderr: " << c.err;
  EXPECT_EQ(c.err.find("warning:", first + 1), std::string::npos) << "said more than once: " << c.err;
  EXPECT_NE(c.err.find("SCHED_FIFO priority 30 for loop 'servo' not permitted"), std::string::npos) << c.err;
  EXPECT_NE(c.out.find("summary (real clock)"), std::string::npos) << "and the part still ran";
}
#endif
