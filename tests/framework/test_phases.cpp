// The cost side of the scheduler (issue: step cost): hooks a module does not override are
// never called or timed, phases without work are not run, a timed cycle reads the clock once
// per hook, headless stepping by cycles, and bulk writes of a vector.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "mca/part.h"
#include "module_state.h"  // the framework's side of a module: its planned phases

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
  EXPECT_TRUE(detail::implements(s, true));
  EXPECT_FALSE(detail::implements(s, false));
  EXPECT_FALSE(detail::implements(c, true));
  EXPECT_TRUE(detail::implements(c, false));
  EXPECT_TRUE(detail::implements(b, true));
  EXPECT_TRUE(detail::implements(b, false));
  EXPECT_FALSE(detail::implements(n, true));
  EXPECT_FALSE(detail::implements(n, false));
  const Module& base = m;
  EXPECT_FALSE(detail::implements(base, true));
  EXPECT_TRUE(detail::implements(base, false));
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
  EXPECT_EQ(detail::phases(a), 1u);
  EXPECT_EQ(detail::phases(c), 3u) << "control(), and its SO edge in the sense phase";
  EXPECT_EQ(detail::phases(n), 0u);
  EXPECT_EQ(detail::phases(g), 3u);
  EXPECT_EQ(detail::phases(quiet), 1u);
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

TEST(Phases, BulkWriteSeesEveryDifferenceAtEveryPositionAndNaN) {
  for (size_t n = 1; n <= 9; ++n) {  // pairs of two and the odd tail
    for (size_t at = 0; at < n; ++at) {
      std::vector<ElementSpec> e;
      for (size_t i = 0; i < n; ++i) e.push_back({"e" + std::to_string(i), "", 1.0, ""});
      DataVector v;
      v.declare(e);
      v.freeze();
      std::vector<double> x(n, 1.0);
      v.write(x.data(), n);
      EXPECT_FALSE(v.changed()) << "n " << n << ": equal values";
      x[at] = 2.0;
      v.write(x.data(), n);
      EXPECT_TRUE(v.changed()) << "n " << n << ", element " << at << " differs";
      EXPECT_EQ(v[at], 2.0);
      v.clear_changed();
      x[at] = std::nan("");
      v.write(x.data(), n);
      v.clear_changed();
      v.write(x.data(), n);
      EXPECT_TRUE(v.changed()) << "n " << n << ": NaN counts as new every time, as with set()";
      v.clear_changed();
      x[at] = 0.0;
      v.write(x.data(), n);
      v.clear_changed();
      x[at] = -0.0;
      v.write(x.data(), n);
      EXPECT_FALSE(v.changed()) << "n " << n << ": -0 == +0";
    }
  }
}

class SenseCount : public Module {
 public:
  SoBlock out{this, "x", 8};
  SiBlock in{this, "y", 8};
  void sense() override {
    double v[8];
    for (size_t i = 0; i < 8; ++i) v[i] = in[i] + 1;
    out.assign(v);
  }
};

TEST(Schedule, ValuesOfALoopLiveInOneArenaInExecutionOrder) {
  Part part("p");
  part.add_loop("l", LoopConfig{std::chrono::milliseconds(1)});
  auto& g = part.add_group("g", "l");
  // declared out of order; the sense edges order them c, a, b
  auto& a = g.add<SenseCount>("a");
  auto& b = g.add<SenseCount>("b");
  auto& c = g.add<SenseCount>("c");
  g.connect("c.so", "a.si");
  g.connect("a.so", "b.si");
  part.use_sim_clock(true);
  part.build();
  const Loop::ScheduleInfo info = part.loop("l")->schedule_info();
  EXPECT_EQ(info.sense_steps, 3u) << "c, a, b (g has no interface: no entry or exit step)";
  EXPECT_EQ(info.control_steps, 0u) << "nobody has a control() or a control edge";
  EXPECT_EQ(info.copies, 2u);
  EXPECT_EQ(info.arena_doubles, 3u * 16u);
  // each module's SO follows its SI, and the next module in execution order follows it
  // (SenseCount declares SO first, but the arena holds SI, then SO)
  EXPECT_EQ(c.so().data(), c.si().data() + 8);
  EXPECT_EQ(a.si().data(), c.so().data() + 8);
  EXPECT_EQ(a.so().data(), a.si().data() + 8);
  EXPECT_EQ(b.si().data(), a.so().data() + 8);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(c.si().data()) % 64, 0u) << "the arena starts on a cache line";
  part.run_cycles(3);
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(c.so()[i], 1.0);
    EXPECT_EQ(a.so()[i], 2.0);
    EXPECT_EQ(b.so()[i], 3.0);
  }
  EXPECT_EQ(*part.element("g.b.so.x3"), 3.0) << "element() points into the arena";
  part.stop();
}

class CountingGroup : public Group {
 public:
  int calls = 0;
  void sense() override {
    ++calls;
    Group::sense();
  }
};

TEST(Schedule, AGroupWithAHookOfItsOwnStaysOneStepAndRunsItsChildren) {
  Part part("p");
  part.add_loop("l", LoopConfig{std::chrono::milliseconds(1)});
  auto& g = part.add_group("g", "l");
  auto& sub = g.add<CountingGroup>("sub");
  auto& x = sub.add<SenseOnly>("x");
  auto& y = sub.add<SenseOnly>("y");
  sub.connect("x.so.out", "y.si.in");
  part.use_sim_clock(true);
  auto& obs = part.observe("l", {"g.sub.y.so.out"});
  part.build();
  EXPECT_EQ(part.loop("l")->schedule_info().sense_steps, 1u) << "sub (opaque); g has no interface";
  part.run_cycles(4);
  EXPECT_EQ(sub.calls, 4);
  EXPECT_EQ(x.out(), 1.0);
  EXPECT_EQ(y.out(), 2.0);
  int seen = 0;
  while (std::optional<Sample> s = obs.pop()) {
    ++seen;
    ASSERT_EQ(s->values.size(), 1u);
    EXPECT_EQ(s->values[0], 2.0) << "an observer made before build() reads the arena (cycle " << s->cycle << ")";
  }
  EXPECT_EQ(seen, 4);
  part.stop();
}

TEST(HookClock, TicksConvertToNanosecondsOfTheMonotonicClock) {
  // a correctness check of the conversion, not a performance claim: 100 ms measured with
  // both clocks agree within 5 % (a descheduled thread between the two reads of a pair adds
  // at most what it is descheduled for, on both ends alike)
  const uint64_t t0 = hook_ticks();
  const TimePoint m0 = monotonic_now();
  while (monotonic_now() - m0 < std::chrono::milliseconds(100)) {
  }
  const TimePoint m1 = monotonic_now();
  const uint64_t t1 = hook_ticks();
  const double ns = double(hook_ticks_to_ns(int64_t(t1 - t0)));
  const double ref = double((m1 - m0).count());
  EXPECT_NEAR(ns / ref, 1.0, 0.05) << hook_clock_name() << ": " << ns << " ns for " << ref << " ns";
  EXPECT_EQ(hook_ticks_to_ns(0), 0);
}
