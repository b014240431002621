// After warm-up, 1000 cycles of a 50-module graph allocate nothing: every operator new
// on the loop's thread (the simulated clock runs it on this one) is counted.
#include <gtest/gtest.h>

#include "support/status_assert.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>

#include "control/pid.h"
#include "mca/part.h"
#include "mocks.h"
#include "sim/axis_plant.h"
#include "support/alloc_counter.h"

using namespace mca;
using namespace mca::test;
using std::chrono::milliseconds;

namespace {
class ImgWriter : public Module {
 public:
  BlackboardWriter<cv::Mat> out{this, "img"};
  void sense() override {
    cv::Mat& m = out.begin_write();
    // (cv::Mat::setTo allocates a temporary; a camera driver would copy its frame in)
    std::memset(m.data, int(cycle() & 0xff), m.total() * m.elemSize());
    out.commit();
  }
};
class ImgReader : public Module {
 public:
  BlackboardReader<cv::Mat> in{this, "img"};
  Parameter<double> gain{this, "gain", 1.0, ParamInfo().runtime()};
  double sum = 0;
  void sense() override {
    auto r = in.read();
    if (r) sum += r->at<uchar>(1, 1) * gain();
  }
};
}  // namespace

TEST(Allocation, TheCounterSeesAllocations) {
  // direct calls of operator new (a new-expression may be elided by the compiler)
  test::start_counting_allocations();
  void* a = ::operator new(24);
  void* b = ::operator new[](8);
  uint64_t n = test::stop_counting_allocations();
  ::operator delete(a);
  ::operator delete[](b);
  EXPECT_EQ(n, 2u);
}

TEST(Allocation, FiftyModuleGraphCyclesWithoutHeapAllocation) {
  Part part("alloc");
  part.add_loop("fast", LoopConfig{milliseconds(1)});
  part.add_loop("slow", LoopConfig{milliseconds(4)});
  Group& a = part.add_group("a", "fast");
  Group& b = part.add_group("b", "slow");
  // a: a counter, a 20-stage chain of 4-element pass modules, a PID servo with a plant
  a.add<Counter>("src");
  for (int i = 0; i < 20; ++i) a.add<Pass>("p" + std::to_string(i), nullptr, 4, 1.0, false);
  a.connect("src.so", "p0.si[0]");
  for (int i = 0; i + 1 < 20; ++i) a.connect("p" + std::to_string(i) + ".so", "p" + std::to_string(i + 1) + ".si");
  for (int i = 0; i + 1 < 20; ++i) a.connect("p" + std::to_string(i + 1) + ".co", "p" + std::to_string(i) + ".ci");
  a.add<control::Pid>("pid");
  a.add<sim::AxisPlant>("plant");
  a.connect("plant.so", "pid.si");
  a.connect("pid.co.output", "plant.ci.force");
  a.connect("p19.so[0]", "pid.ci.setpoint");
  a.add<ImgWriter>("cam");
  // b: nested groups and blackboard readers in another loop, fed through a mailbox
  Group& inner = b.add_group("inner");
  inner.declare_interface(VectorKind::kSI, {{"in", "", 0, ""}});
  for (int i = 0; i < 20; ++i) inner.add<Pass>("q" + std::to_string(i), nullptr, 1, 0.5, false);
  inner.connect("self.si", "q0.si");
  for (int i = 0; i + 1 < 20; ++i) inner.connect("q" + std::to_string(i) + ".so", "q" + std::to_string(i + 1) + ".si");
  b.add<ImgReader>("r1");
  b.add<ImgReader>("r2");
  for (int i = 0; i < 4; ++i) b.add<Counter>("c" + std::to_string(i));
  b.add<Pass>("tail", nullptr, 1, 0.0, false);
  b.connect("inner.q19.so", "tail.si");
  part.connect("a.p19.so[1]", "b.inner.si");
  auto board = std::make_unique<Blackboard<cv::Mat>>("img", [](cv::Mat& m) { m.create(480, 640, CV_8UC1); });
  part.add_blackboard(std::move(board));
  part.use_sim_clock(true);
  part.build();
  size_t modules = 0;
  std::function<void(const Module&)> count = [&](const Module& m) {
    if (auto* g = dynamic_cast<const Group*>(&m)) {
      for (const auto& c : g->children()) count(*c);
    } else {
      ++modules;
    }
  };
  count(part.root());
  ASSERT_GE(modules, 50u);
  part.start();
  part.run_for(milliseconds(100));  // warm-up
  // a runtime parameter change queued before the measured window is applied inside it
  ASSERT_TRUE(mca::test::is_ok(part.set_parameter("b.r1.gain", "2.0")));
  ASSERT_TRUE(mca::test::is_ok(part.set_value("a.pid.ci.setpoint_rate", 0.5)));
  test::start_counting_allocations();
  part.run_for(milliseconds(1000));  // 1000 cycles of loop a, 250 of loop b
  uint64_t during = test::stop_counting_allocations();
  EXPECT_EQ(part.loop("fast")->stats().cycles, 1100u);
  EXPECT_EQ(during, 0u) << "heap allocations during 1000 cycles";
  EXPECT_GT(static_cast<ImgReader&>(part.get("b.r1")).sum, 0.0);
}

namespace {
// Throws every cycle: a short message during the warm-up, a longer one later (a module that
// fails differently later). The exceptions are copies of prebuilt ones, whose message strings
// are shared, so the throw itself calls no operator new; __cxa_allocate_exception takes the
// exception object from malloc, which this counter does not see.
class Faulting : public Module {
 public:
  SoElement x{this, "x"};
  bool long_message = false;
  void sense() override {
    static const std::runtime_error short_error("short");
    static const std::runtime_error long_error(
        "a much longer message than the one before: the sensor cable is unplugged and the I/O thread reports "
        "nothing but timeouts since");
    x.set(double(cycle()));
    if (long_message) throw long_error;
    throw short_error;
  }
};
}  // namespace

// The fault path on the loop thread - catching, counting, keeping the message, queueing the
// report - allocates nothing; the report is printed by the thread that runs the part.
TEST(Allocation, AFaultingModuleCyclesWithoutHeapAllocation) {
  Part part("alloc");
  part.add_loop("fast", LoopConfig{milliseconds(1)});
  Group& a = part.add_group("a", "fast");
  auto& bad = a.add<Faulting>("bad");
  a.add<Pass>("after", nullptr, 1, 1.0, false);
  a.connect("bad.so", "after.si");
  part.use_sim_clock(true);
  part.build();
  part.start();
  part.run_for(milliseconds(100));  // warm-up, 100 faults
  bad.long_message = true;
  test::start_counting_allocations();
  part.run_for(milliseconds(1000));  // 1000 faults, with a message longer than any before
  uint64_t during = test::stop_counting_allocations();
  part.stop();
  EXPECT_EQ(bad.stats().faults, 1100u);
  EXPECT_EQ(during, 0u) << "heap allocations during 1000 faulting cycles";
  EXPECT_NE(bad.stats().last_fault.find("the sensor cable is unplugged"), std::string::npos) << bad.stats().last_fault;
}
