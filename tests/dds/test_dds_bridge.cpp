// mcakit::dds in one process: a part publishes a vector and subscribes to the same topic
// (Cyclone delivers within the participant), so a sample goes through the whole remote edge -
// tap, publishing thread, DDS, listener, mailbox, subscription module, edge into the target.
// The loop allocates nothing while it does (counted on the loop's thread: the simulated clock
// runs the loop on this one), and never calls DDS.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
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

}  // namespace
