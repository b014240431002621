// mcakit::dds in one process: a part publishes a vector and subscribes to the same topic
// (Cyclone delivers within the participant), so a sample goes through the whole remote edge -
// tap, publishing thread, DDS, listener, mailbox, subscription module, edge into the target.
// The loop allocates nothing while it does (counted on the loop's thread: the simulated clock
// runs the loop on this one), and never calls DDS.
#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include "mca/config.h"
#include "mca/dds_bridge.h"
#include "mca/part.h"
#include "mca/remote.h"
#include "support/alloc_counter.h"

namespace fs = std::filesystem;
using namespace mca;
using namespace std::chrono_literals;

namespace {

std::unique_ptr<Part> load_text(const std::string& text) {
  fs::path p = fs::temp_directory_path() / ("mca_dds_bridge_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << text;
  auto part = load_part(p.string());
  fs::remove(p);
  return part;
}

TEST(DdsBridge, LoopbackRemoteEdgeCyclesWithoutHeapAllocation) {
  setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
  auto part = load_text(R"(part: loopback
loops:
  fast: {period: 1ms}
groups:
  hand:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: 63
  publish:
    - {topic: mcakit_test/loopback, from: "hand.features.si[0:8]"}
  subscribe:
    - {topic: mcakit_test/loopback, to: "hand.features.si[8:16]", name: back, max_age: 1s}
)");
  part->use_sim_clock(true);
  DdsBridge bridge(*part);
  const DataVector& si = part->get("hand.features").si();
  const std::string first = si.element(0).name;
  const double* alive = part->element("hand.back.so.back_alive");
  part->start();
  bridge.start();
  // warm-up: until the value came back through DDS (a signal, bounded in wall time)
  ASSERT_EQ(part->set_value("hand.features.si." + first, 5.0), "");
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (!(si[8] == 5.0) && std::chrono::steady_clock::now() < end) part->run_cycles(1);
  ASSERT_EQ(si[8], 5.0) << "nothing came back through DDS";
  EXPECT_EQ(*alive, 1.0);
  ASSERT_EQ(part->set_value("hand.features.si." + first, 6.0), "");
  part->run_cycles(10);
  const auto& in = dynamic_cast<const RemoteInput&>(part->get("hand.back"));
  const uint64_t before = in.received.load();
  test::start_counting_allocations();
  for (int k = 0; k < 1000; ++k) part->run_cycles(1);
  const uint64_t during = test::stop_counting_allocations();
  EXPECT_EQ(during, 0u) << "heap allocations on the loop's thread during 1000 cycles with remote edges";
  // samples kept flowing meanwhile (DDS threads) - until the loop is done they may lag
  while (in.received.load() == before && std::chrono::steady_clock::now() < end) part->run_cycles(1);
  EXPECT_GT(in.received.load(), before);
  bridge.stop();
  part->stop();
  std::ostringstream s;
  bridge.print_summary(s);
  EXPECT_NE(s.str().find("publish   rt/mcakit_test/loopback (std_msgs/msg/Float64MultiArray, 8 values"), std::string::npos) << s.str();
  EXPECT_NE(s.str().find("rejected 0 of a wrong size and 0 with NaN/inf"), std::string::npos) << s.str();
}

// The publishing thread polls around the moment a sample is due (DdsBridge's cycle-synchronous
// hand-over). Polling must give the CPU away: when the loop's thread wakes on the CPU where the
// publisher polls, the loop runs at once and its sample is met while polling. A poll that kept
// the CPU would hold the loop's cycle back until the polling window ended, and then it met no
// sample at all (seen in bench_dds: a third of the cycles waited up to 50 us for it).
// Here the loop's thread (this one) and the publishing thread share one CPU at the same
// SCHED_FIFO priority, so that other work on the machine cannot come between them and neither
// preempts the other: the loop runs while the publisher polls only if the poll yields.
TEST(DdsBridge, PollingGivesTheCpuToTheLoopSharingIt) {
  setenv("CYCLONEDDS_URI", ("file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml").c_str(), 1);
  auto part = load_text(R"(part: one_cpu
loops:
  fast: {period: 1ms}
groups:
  hand:
    loop: fast
    modules:
      features: {type: tactile.Features}
remote:
  domain: 62
  publish:
    - {topic: mcakit_test/one_cpu, from: "hand.features.si[0:8]"}
  subscribe:
    - {topic: mcakit_test/one_cpu, to: "hand.features.si[8:16]", name: back, max_age: 1s}
)");
  part->use_sim_clock(true);  // the loop's cycles run on this thread, one per real millisecond below
  DdsBridge bridge(*part);    // Cyclone's threads: normal scheduling, any CPU
  cpu_set_t all, one;
  ASSERT_EQ(sched_getaffinity(0, sizeof all, &all), 0);
  CPU_ZERO(&one);
  CPU_SET(sched_getcpu(), &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);
  sched_param normal{}, fifo{};
  fifo.sched_priority = 10;
  ASSERT_EQ(sched_setscheduler(0, SCHED_FIFO, &fifo), 0)
      << "this test needs SCHED_FIFO (root or CAP_SYS_NICE): " << std::strerror(errno);
  part->start();
  bridge.start();  // the publishing thread inherits the CPU and the priority
  const auto end = std::chrono::steady_clock::now() + 20s;
  timespec next;
  auto one_cycle = [&] {  // a 1 kHz loop on the real clock, as a deployed part's
    next.tv_nsec += 1000000;
    if (next.tv_nsec >= 1000000000) next.tv_nsec -= 1000000000, ++next.tv_sec;
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    part->run_cycles(1);
  };
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (!bridge.all_matched() && std::chrono::steady_clock::now() < end) one_cycle();
  const bool matched = bridge.all_matched();
  const DdsBridge::HandOver before = bridge.hand_over();
  for (int k = 0; matched && k < 400; ++k) one_cycle();
  const DdsBridge::HandOver after = bridge.hand_over();
  sched_setscheduler(0, SCHED_OTHER, &normal);
  sched_setaffinity(0, sizeof all, &all);
  bridge.stop();
  part->stop();
  ASSERT_TRUE(matched) << "the loopback endpoints did not match";
  const uint64_t polled = after.polled - before.polled, woken = after.woken - before.woken;
  std::printf("of 400 samples the publishing thread met %llu while polling, %llu after a sleep\n", (unsigned long long)polled,
              (unsigned long long)woken);
  // A poll that keeps the CPU meets none here; one that yields meets most.
  EXPECT_GE(polled, 200u) << "of 400 samples the publishing thread met " << polled << " while polling and " << woken
                          << " after a sleep";
}

}  // namespace
