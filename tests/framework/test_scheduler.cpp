// Headless scheduler tests on the simulated clock: order derived from edges, changed
// flags, edge kinds, selections, multi-rate loops, mailboxes, runtime parameters,
// blackboards across loops, fault isolation and deterministic repeats.
#include <gtest/gtest.h>

#include "support/status_assert.h"

#include "support/source_path.h"
#include "mca/part.h"
#include "mocks.h"

using namespace mca;
using namespace mca::test;
using std::chrono::milliseconds;

namespace {

std::vector<std::string> phase_events(const Log& log, const std::string& suffix) {
  std::vector<std::string> out;
  for (const auto& e : log.events)
    if (e.size() > suffix.size() && e.compare(e.size() - suffix.size(), suffix.size(), suffix) == 0) out.push_back(e);
  return out;
}

struct OneLoop {
  Part part{"t"};
  Group* g;
  explicit OneLoop(Duration period = milliseconds(10)) {
    part.add_loop("main", LoopConfig{period});
    g = &part.add_group("g", "main");
    part.use_sim_clock(true);
  }
};

}  // namespace

TEST(Scheduler, SenseOrderFollowsEdgesNotDeclaration) {
  OneLoop t;
  Log log;
  t.g->add<Pass>("c", &log);
  t.g->add<Pass>("b", &log);
  t.g->add<Pass>("a", &log);
  t.g->connect("a.so", "b.si");
  t.g->connect("b.so", "c.si");
  t.part.start();
  t.part.run_for(milliseconds(10));
  EXPECT_EQ(phase_events(log, ".sense"), (std::vector<std::string>{"a.sense", "b.sense", "c.sense"}));
  // no control edges: declaration order
  EXPECT_EQ(phase_events(log, ".control"), (std::vector<std::string>{"c.control", "b.control", "a.control"}));
}

TEST(Scheduler, ControlOrderFollowsControlEdges) {
  OneLoop t;
  Log log;
  t.g->add<Pass>("a", &log);
  t.g->add<Pass>("b", &log);
  t.g->connect("b.co", "a.ci");  // b before a in control; sense keeps declaration order
  t.part.start();
  t.part.run_for(milliseconds(10));
  EXPECT_EQ(log.events, (std::vector<std::string>{"a.sense", "b.sense", "b.control", "a.control"}));
}

TEST(Scheduler, DiamondRunsJoinAfterBothBranches) {
  OneLoop t;
  Log log;
  t.g->add<Pass>("d", &log);
  t.g->add<Pass>("c", &log, 1, 10.0);
  t.g->add<Pass>("b", &log, 1, 1.0);
  auto& a = t.g->add<Counter>("a");
  (void)a;
  auto& d2 = t.g->add<Pass>("d2", &log, 2);
  t.g->connect("a.so", "b.si");
  t.g->connect("a.so", "c.si");
  t.g->connect("b.so", "d2.si.x0");
  t.g->connect("c.so", "d2.si.x1");
  t.g->connect("d2.so.x0", "d.si");
  t.part.start();
  t.part.run_for(milliseconds(30));
  auto s = phase_events(log, ".sense");
  ASSERT_EQ(s.size(), 12u);
  EXPECT_EQ(std::vector<std::string>(s.begin(), s.begin() + 4),
            (std::vector<std::string>{"c.sense", "b.sense", "d2.sense", "d.sense"}));
  // values propagate through the whole diamond within one cycle: cycle 2 -> b = 3, c = 12
  EXPECT_EQ(d2.so()[0], 3.0);
  EXPECT_EQ(d2.so()[1], 12.0);
}

TEST(Scheduler, NestedGroupsOrderAndInterfaceEdges) {
  Part part("t");
  part.add_loop("main", LoopConfig{milliseconds(10)});
  part.use_sim_clock(true);
  Log log;
  Group& top = part.add_group("top", "main");
  top.add<Pass>("sink", &log);
  Group& inner = top.add_group("inner");
  inner.declare_interface(VectorKind::kSI, {{"in", "", 0, ""}});
  inner.declare_interface(VectorKind::kSO, {{"out", "", 0, ""}});
  inner.add<Pass>("q", &log, 1, 100.0);
  inner.add<Pass>("p", &log, 1, 1.0);
  inner.connect("self.si", "p.si");
  inner.connect("p.so", "q.si");
  inner.connect("q.so", "self.so");
  top.add<Counter>("src");
  top.connect("src.so", "inner.si");
  top.connect("inner.so", "sink.si");
  part.start();
  part.run_for(milliseconds(50));  // cycles 0..4
  auto s = phase_events(log, ".sense");
  EXPECT_EQ(std::vector<std::string>(s.begin(), s.begin() + 3), (std::vector<std::string>{"p.sense", "q.sense", "sink.sense"}));
  auto& sink = static_cast<Pass&>(part.get("top.sink"));
  EXPECT_EQ(sink.so()[0], 4.0 + 1.0 + 100.0) << "same-cycle propagation through the nested group";
}

TEST(Scheduler, EdgeAcrossNestedGroupsOrdersTheEnclosingChildren) {
  OneLoop t;
  Log log;
  Group& b = t.g->add_group("b");
  b.add<Pass>("inner", &log);
  Group& a = t.g->add_group("a");
  a.add<Pass>("deep", &log);
  t.g->connect("a.deep.so", "b.inner.si");  // orders a before b although b was declared first
  t.part.start();
  t.part.run_for(milliseconds(10));
  EXPECT_EQ(phase_events(log, ".sense"), (std::vector<std::string>{"deep.sense", "inner.sense"}));
}

TEST(Scheduler, ChangedFlagsOnlyWhenNewValuesArrive) {
  OneLoop t;
  class Step : public Module {
   public:
    Step() { declare(VectorKind::kSO, {{"v", "", 0, ""}}); }
    void sense() override { so().set(0, cycle() < 3 ? 1.0 : 2.0); }
  };
  t.g->add<Step>("s");
  auto& p = t.g->add<Pass>("p");
  t.g->connect("s.so", "p.si");
  t.part.start();
  t.part.run_for(milliseconds(60));  // 6 cycles
  // cycle 0: start marks everything changed; cycles 1,2 same value; 3 new value; 4,5 same
  EXPECT_EQ(p.sense_changed, (std::vector<bool>{true, false, false, true, false, false}));
  EXPECT_EQ(p.control_changed.front(), true);
  EXPECT_EQ(p.control_changed.back(), false);
}

TEST(Scheduler, EdgeKindsAndTheOneCycleDelay) {
  OneLoop t;
  t.g->add<Counter>("c");
  auto& same = t.g->add<Recorder>("same");     // SO -> SI
  auto& ctrl = t.g->add<Recorder>("ctrl");     // CO -> CI
  auto& s2c = t.g->add<Recorder>("s2c");       // SO -> CI
  auto& delayed = t.g->add<Recorder>("delayed");  // CO -> SI
  t.g->connect("c.so", "same.si");
  t.g->connect("c.co", "ctrl.ci");
  t.g->connect("c.so", "s2c.ci");
  t.g->connect("c.co", "delayed.si");
  t.part.start();
  t.part.run_for(milliseconds(40));
  ASSERT_EQ(same.si_values.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(same.si_values[k][0], double(k));
    EXPECT_EQ(ctrl.ci_values[k][0], double(k));
    EXPECT_EQ(s2c.ci_values[k][0], double(k));
    EXPECT_EQ(delayed.si_values[k][0], k == 0 ? -1.0 : double(k - 1)) << "CO->SI arrives one cycle later";
  }
  auto kinds = std::vector<EdgeKind>{};
  for (const auto& e : t.part.edges()) kinds.push_back(e.kind);
  EXPECT_EQ(kinds, (std::vector<EdgeKind>{EdgeKind::kSense, EdgeKind::kControl, EdgeKind::kSenseToControl,
                                          EdgeKind::kControlToSense}));
}

TEST(Scheduler, PermutationsRangesMapsAndNameMatching) {
  OneLoop t;
  class Src : public Module {
   public:
    Src() { declare(VectorKind::kSO, {{"a", "", 1, ""}, {"b", "", 2, ""}, {"c", "", 3, ""}, {"d", "", 4, ""}}); }
    void sense() override { so().set(0, 1); }
  };
  class Dst : public Module {
   public:
    Dst() {
      declare(VectorKind::kSI, {{"p", "", 0, ""}, {"q", "", 0, ""}, {"r", "", 0, ""}});
      declare(VectorKind::kCI, {{"d", "", 0, ""}, {"z", "", 0, ""}, {"b", "", 0, ""}});
    }
  };
  t.g->add<Src>("s");
  auto& perm = t.g->add<Dst>("perm");
  auto& range = t.g->add<Dst>("range");
  auto& named = t.g->add<Dst>("named");
  t.g->connect("s.so[2, 0, 3]", "perm.si");              // permutation as a list
  t.g->connect("s.so[1:3]", "range.si[1:3]");            // index ranges
  t.g->connect(EdgeSpec{"s.so", "named.si", {{"d", "p"}, {"a", "r"}}, false, {}});  // explicit map
  t.g->connect(EdgeSpec{"s.so", "named.ci", {}, true, {}});                        // match names: b, d
  t.part.start();
  t.part.run_for(milliseconds(10));
  EXPECT_EQ(std::vector<double>(perm.si().data(), perm.si().data() + 3), (std::vector<double>{3, 1, 4}));
  EXPECT_EQ(std::vector<double>(range.si().data(), range.si().data() + 3), (std::vector<double>{0, 2, 3}));
  EXPECT_EQ(std::vector<double>(named.si().data(), named.si().data() + 3), (std::vector<double>{4, 0, 1}));
  EXPECT_EQ(std::vector<double>(named.ci().data(), named.ci().data() + 3), (std::vector<double>{4, 0, 2}));
}

TEST(Scheduler, CycleIsAnErrorWithTheWholePath) {
  OneLoop t;
  t.g->add<Pass>("a");
  t.g->add<Pass>("b");
  t.g->add<Pass>("c");
  t.g->add<Pass>("free");
  t.g->connect("a.so", "b.si");
  t.g->connect("b.so", "c.si");
  t.g->connect("c.so.x0", "a.si.x0");
  try {
    t.part.build();
    FAIL() << "a cycle must not build";
  } catch (const ConfigError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("cycle in the sense phase of group 'g'"), std::string::npos) << m;
    EXPECT_NE(m.find("a.so -> b.si -> b.so -> c.si -> c.so.x0 -> a.si.x0 -> a"), std::string::npos) << m;
  }
}

TEST(Scheduler, ControlToSenseEdgeBreaksACycle) {
  OneLoop t;
  t.g->add<Pass>("a");
  t.g->add<Pass>("b");
  t.g->connect("a.so", "b.si");
  t.g->connect("b.co", "a.si");  // feedback with a one-cycle delay: legal
  EXPECT_NO_THROW(t.part.build());
}

TEST(Scheduler, MultiRateLoopsRunExactCyclesInVirtualTime) {
  Part part("t");
  part.add_loop("fast", LoopConfig{milliseconds(5)});
  part.add_loop("vision", LoopConfig{milliseconds(33)});
  part.add_loop("khz", LoopConfig{std::chrono::microseconds(1000)});
  part.add_group("a", "fast").add<Counter>("c");
  part.add_group("b", "vision").add<Counter>("c");
  part.add_group("k", "khz").add<Counter>("c");
  part.use_sim_clock(true);
  part.start();
  part.run_for(std::chrono::seconds(1));
  EXPECT_EQ(part.loop("fast")->stats().cycles, 200u);
  EXPECT_EQ(part.loop("vision")->stats().cycles, 31u);  // t = 0, 33, ..., 990 ms
  EXPECT_EQ(part.loop("khz")->stats().cycles, 1000u);
  EXPECT_EQ(part.sim_now(), std::chrono::seconds(1));
  part.run_for(std::chrono::seconds(1));
  EXPECT_EQ(part.loop("vision")->stats().cycles, 61u);  // 1023 ... 1980 ms
  EXPECT_EQ(part.loop("fast")->stats().cycles, 400u);
}

TEST(Scheduler, CrossLoopEdgesGoThroughMailboxes) {
  Part part("t");
  part.add_loop("fast", LoopConfig{milliseconds(5), 20});
  part.add_loop("slow", LoopConfig{milliseconds(20), 10});
  part.add_group("producer", "fast").add<Counter>("c");
  auto& rec = part.add_group("consumer", "slow").add<Recorder>("r");
  part.connect("producer.c.so", "consumer.r.si");
  part.use_sim_clock(true);
  part.start();
  part.run_for(milliseconds(100));
  ASSERT_EQ(part.edges().size(), 1u);
  EXPECT_TRUE(part.edges()[0].cross_loop);
  EXPECT_EQ(part.edges()[0].from_loop, "fast");
  ASSERT_EQ(rec.si_values.size(), 5u);
  // At t = 20k ms the fast loop (higher priority, runs first on ties) has done cycle 4k.
  for (size_t k = 0; k < rec.si_values.size(); ++k) EXPECT_EQ(rec.si_values[k][0], double(4 * k)) << k;
}

namespace {
class Gain : public Module {
 public:
  Parameter<double> gain{this, "gain", 1.0, ParamInfo().runtime()};
  Parameter<double> size{this, "size", 1.0};  // static
  Part* part = nullptr;
  std::vector<double> seen;
  Gain() { declare(VectorKind::kSO, {{"y", "", 0, ""}}); }
  void sense() override {
    seen.push_back(gain());
    if (cycle() == 2 && part) {
      // a tool writing in the middle of a cycle: must not take effect before the next one
      EXPECT_TRUE(mca::test::is_ok(part->set_parameter("g.m.gain", "5")));
    }
    so().set(0, gain());
  }
};
class GainReader : public Module {
 public:
  std::vector<double> seen;
  const Gain* g = nullptr;
  void sense() override { seen.push_back(g->gain()); }
};
}  // namespace

TEST(Scheduler, RuntimeParameterChangesLandOnCycleBoundaries) {
  OneLoop t;
  auto& m = t.g->add<Gain>("m");
  auto& r = t.g->add<GainReader>("r");
  m.part = &t.part;
  r.g = &m;
  t.part.start();
  t.part.run_for(milliseconds(50));
  EXPECT_EQ(m.seen, (std::vector<double>{1, 1, 1, 5, 5}));
  EXPECT_EQ(r.seen, (std::vector<double>{1, 1, 1, 5, 5})) << "later modules of the same cycle still see the old value";
  EXPECT_NE(t.part.set_parameter("g.m.size", "2").message().find("is static"), std::string::npos);
  EXPECT_NE(t.part.set_parameter("g.m.gain", "x").message().find("expects a finite number"), std::string::npos);
  EXPECT_NE(t.part.set_parameter("g.m.nope", "1").message().find("known: gain, size"), std::string::npos);
  EXPECT_TRUE(mca::test::is_ok(t.part.set_value("g.m.so.y", 42.0)));
  t.part.run_for(milliseconds(10));
  EXPECT_EQ(m.seen.back(), 5.0);
}

namespace {
class ImageWriter : public Module {
 public:
  BlackboardWriter<cv::Mat> out{this, "image", "test image"};
  void sense() override {
    cv::Mat& m = out.begin_write();
    m.setTo(cv::Scalar(double(cycle() % 200)));
    out.commit();
  }
};
class ImageReader : public Module {
 public:
  BlackboardReader<cv::Mat> in{this, "image"};
  std::vector<std::pair<uint64_t, int>> seen;  // sequence, pixel value
  std::vector<const uchar*> buffers;
  void sense() override {
    auto r = in.read();
    if (!r) return;
    seen.emplace_back(r.sequence(), int(r->at<uchar>(10, 10)));
    buffers.push_back(r->data);
    EXPECT_EQ(r->rows, 480);
    EXPECT_EQ(r->cols, 640);
  }
};
}  // namespace

TEST(Scheduler, BlackboardReaderInAnotherLoop) {
  Part part("t");
  part.add_loop("cam", LoopConfig{milliseconds(10), 5});
  part.add_loop("proc", LoopConfig{milliseconds(30), 1});
  part.add_group("cam", "cam").add<ImageWriter>("w");
  auto& r = part.add_group("proc", "proc").add<ImageReader>("r");
  auto board = std::make_unique<Blackboard<cv::Mat>>("image", [](cv::Mat& m) { m.create(480, 640, CV_8UC1); });
  part.add_blackboard(std::move(board));
  part.use_sim_clock(true);
  part.start();
  part.run_for(milliseconds(90));
  ASSERT_EQ(r.seen.size(), 3u);
  // the camera runs first on ties: at t = 30k ms it has published cycle 3k (sequence 3k + 1)
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(r.seen[k].first, 3 * k + 1);
    EXPECT_EQ(r.seen[k].second, int(3 * k));
  }
  EXPECT_EQ(part.blackboard("image")->writer, "cam.w");
  EXPECT_EQ(part.blackboard("image")->readers, (std::vector<std::string>{"proc.r"}));
}

namespace {
class Faulty : public Module {
 public:
  Faulty() { declare(VectorKind::kSO, {{"v", "", 0, ""}}); }
  void sense() override {
    so().set(0, double(cycle()) * 10.0);
    if (cycle() >= 3 && cycle() <= 5) throw std::runtime_error("sensor cable unplugged");
  }
};
}  // namespace

TEST(Scheduler, ModuleFaultIsIsolatedAndOutputsHold) {
  OneLoop t;
  t.g->add<Faulty>("bad");
  auto& rec = t.g->add<Recorder>("after");
  auto& other = t.g->add<Counter>("other");
  auto& rec2 = t.g->add<Recorder>("r2");
  t.g->connect("bad.so", "after.si");
  t.g->connect("other.so", "r2.si");
  t.part.start();
  t.part.run_for(milliseconds(80));  // 8 cycles
  std::vector<double> got;
  for (auto& v : rec.si_values) got.push_back(v[0]);
  EXPECT_EQ(got, (std::vector<double>{0, 10, 20, 20, 20, 20, 60, 70}));
  EXPECT_EQ(rec2.si_values.back()[0], 7.0) << "the rest of the part keeps running";
  const ModuleStats& s = t.part.get("g.bad").stats();
  EXPECT_EQ(s.faults, 3u);
  EXPECT_EQ(s.last_fault, "sensor cable unplugged");
  (void)other;
  std::ostringstream summary;
  t.part.print_summary(summary);
  EXPECT_NE(summary.str().find("g.bad"), std::string::npos);
  EXPECT_NE(summary.str().find("last fault: sensor cable unplugged"), std::string::npos);
}

TEST(Scheduler, ObserverSeesEveryCycleInOrder) {
  OneLoop t;
  t.g->add<Counter>("c");
  Observer& obs = t.part.observe("main", {"g.c.so.value"}, 64);
  t.part.start();
  t.part.run_for(milliseconds(100));
  for (uint64_t k = 0; k < 10; ++k) {
    std::optional<Sample> s = obs.pop();
    ASSERT_TRUE(s);
    EXPECT_EQ(s->cycle, k);
    EXPECT_EQ(s->time, milliseconds(10 * k));
    ASSERT_EQ(s->values.size(), 1u);
    EXPECT_EQ(s->values[0], double(k));
  }
  EXPECT_FALSE(obs.pop());
  t.part.run_for(milliseconds(1000));  // 100 more cycles into a ring of 64: lossy, counted
  EXPECT_EQ(obs.dropped(), 36u);
}

#include "mca/config.h"

namespace {
std::vector<std::vector<double>> trace_axis_part(Duration d) {
  auto part = load_part(mca::test::source_path("config/axis_part.yaml"));
  part->use_sim_clock(true);
  Observer& obs = part->observe("servo", {"axis.servo.plant.so.position", "axis.servo.pid.co.output",
                                          "axis.trajectory.ci.target"}, 1 << 16);
  part->start();
  part->run_for(d);
  part->stop();
  std::vector<std::vector<double>> rows;
  while (std::optional<Sample> s = obs.pop()) {
    std::vector<double> v = s->values.to_vector();
    v.push_back(double(s->cycle));
    v.push_back(double(s->time.count()));
    rows.push_back(v);
  }
  EXPECT_EQ(obs.dropped(), 0u);
  return rows;
}
}  // namespace

TEST(Scheduler, DeterministicRepeatGivesIdenticalTraces) {
  auto a = trace_axis_part(std::chrono::seconds(4));
  auto b = trace_axis_part(std::chrono::seconds(4));
  ASSERT_EQ(a.size(), 4000u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "row " << i;  // bit-identical doubles
  // and the example part does its job: the axis follows the waypoints through the mailbox
  EXPECT_EQ(a[1000][2], 0.0);
  EXPECT_EQ(a[1600][2], 0.5) << "second waypoint after 1.5 s";
  EXPECT_NEAR(a[2999][0], 0.5, 0.002) << "the axis settled on it";
  EXPECT_EQ(a[3100][2], -0.3);
}
