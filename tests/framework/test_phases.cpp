// The cost side of the scheduler (issue: step cost): hooks a module does not override are
// never called or timed, phases without work are not run, a timed cycle reads the clock once
// per hook, headless stepping by cycles, and bulk writes of a vector.
#include <gtest/gtest.h>

#include "mca/part.h"

using namespace mca;

namespace {

class SenseOnly : public Module {
 public:
  SiElement in{this, "in"};
  SoElement out{this, "out"};
  void sense() override { out.set(in() + 1); }
};
class ControlOnly : public Module {
 public:
  CiElement in{this, "in"};
  CoElement out{this, "out"};
  SoElement seen{this, "seen", "", 0, "written in control(): still reaches the next module"};
  void control() override {
    out.set(in() * 2);
    seen.set(seen() + 1);
  }
};
class Both : public SenseOnly {
 public:
  void control() override {}
};
class Nothing : public Module {
 public:
  SiElement in{this, "in"};
};
// Module not as the first base: the vtable of the Module subobject is the one read
struct Other {
  virtual ~Other() = default;
  virtual int f() { return 1; }
  double pad = 0;
};
class SecondBase : public Other, public Module {
 public:
  void control() override {}
};

}  // namespace

TEST(Phases, OverriddenHooksAreKnownWithoutCallingThem) {
  SenseOnly s;
  ControlOnly c;
  Both b;
  Nothing n;
  SecondBase m;
  EXPECT_TRUE(s.implements(true));
  EXPECT_FALSE(s.implements(false));
  EXPECT_FALSE(c.implements(true));
  EXPECT_TRUE(c.implements(false));
  EXPECT_TRUE(b.implements(true));
  EXPECT_TRUE(b.implements(false));
  EXPECT_FALSE(n.implements(true));
  EXPECT_FALSE(n.implements(false));
  const Module& base = m;
  EXPECT_FALSE(base.implements(true));
  EXPECT_TRUE(base.implements(false));
}

TEST(Phases, HooksNotOverriddenAreNeitherCalledNorTimedAndValuesStillFlow) {
  Part part("p");
  LoopConfig lc{std::chrono::milliseconds(1)};
  lc.timing = HookTiming::kAll;
  part.add_loop("l", lc);
  auto& g = part.add_group("g", "l");
  auto& a = g.add<SenseOnly>("a");
  auto& c = g.add<ControlOnly>("c");
  auto& b = g.add<SenseOnly>("b");
  auto& n = g.add<Nothing>("n");
  auto& quiet = part.add_group("quiet", "l");  // only sense work: its control phase is not run
  quiet.add<SenseOnly>("q");
  g.connect("a.so.out", "b.si.in");
  g.connect("c.so.seen", "n.si.in");  // an SO written in control() flows through the sense phase
  part.use_sim_clock(true);
  part.build();
  EXPECT_EQ(a.phases(), 1u);
  EXPECT_EQ(c.phases(), 3u) << "control(), and its SO edge in the sense phase";
  EXPECT_EQ(n.phases(), 0u);
  EXPECT_EQ(g.phases(), 3u);
  EXPECT_EQ(quiet.phases(), 1u);
  part.run_cycles(10);
  EXPECT_EQ(a.stats().sense.timed, 10u);
  EXPECT_EQ(a.stats().control.timed, 0u) << "no control(): not called, not timed";
  EXPECT_EQ(c.stats().sense.timed, 0u);
  EXPECT_EQ(c.stats().control.timed, 10u);
  EXPECT_EQ(n.stats().sense.timed + n.stats().control.timed, 0u);
  EXPECT_EQ(b.so()[0], 2.0) << "a: 0 + 1, b: 1 + 1";
  EXPECT_GE(n.si()[0], 9.0) << "c's SO written in control() reached n (a cycle later)";
  part.stop();
}

TEST(Phases, RunCyclesStepsTheFastestOrANamedLoop) {
  Part part("p");
  part.add_loop("fast", LoopConfig{std::chrono::milliseconds(1)});
  part.add_loop("slow", LoopConfig{std::chrono::milliseconds(3)});
  part.add_group("f", "fast").add<SenseOnly>("m");
  part.add_group("s", "slow").add<SenseOnly>("m");
  part.use_sim_clock(true);
  part.build();
  part.run_cycles(10);
  EXPECT_EQ(part.loop("fast")->stats().cycles, 10u);
  EXPECT_EQ(part.loop("slow")->stats().cycles, 4u) << "at 0, 3, 6, 9 ms";
  EXPECT_EQ(part.sim_now(), TimePoint(std::chrono::milliseconds(9)));
  part.run_cycles(2, "slow");  // at 12 and 15 ms
  EXPECT_EQ(part.loop("slow")->stats().cycles, 6u);
  EXPECT_EQ(part.loop("fast")->stats().cycles, 16u) << "10 .. 15 ms";
  EXPECT_THROW(part.run_cycles(1, "nope"), ConfigError);
  part.stop();
  Part real("r");
  real.add_loop("l", LoopConfig{std::chrono::milliseconds(1)});
  real.add_group("g", "l").add<SenseOnly>("m");
  real.build();
  EXPECT_THROW(real.run_cycles(1), std::logic_error);
}

TEST(Phases, BulkWritesMarkChangedOnlyWhenAValueDiffers) {
  DataVector v;
  v.declare({{"a", "", 0, ""}, {"b", "", 0, ""}, {"c", "", 0, ""}});
  v.freeze();
  const double x[3] = {1, 2, 3};
  v.write(x, 3);
  EXPECT_TRUE(v.changed());
  EXPECT_EQ(v[2], 3.0);
  v.clear_changed();
  v.write(x, 3);
  EXPECT_FALSE(v.changed()) << "the same values: nothing new";
  const double y[2] = {2, 5};
  v.write(1, y, 2);
  EXPECT_TRUE(v.changed());
  EXPECT_EQ(v[0], 1.0);
  EXPECT_EQ(v[2], 5.0);
}
