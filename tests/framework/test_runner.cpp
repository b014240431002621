// One phase runner for loops and opaque groups: the same modules and edges give the same
// calls, input flags, values, faults and hook timings whether a loop unfolds their group into
// its own schedule or an opaque group (a Group subclass with hooks of its own) runs them from
// its hook; and fault counts are per part when two parts share a process.
#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mca/part.h"

using namespace mca;

namespace {

using Trace = std::vector<std::string>;

// SI {a, b} -> SO {a, b} in sense(), CI {c} -> CO {c} in control(); each call appends what
// it saw (its own input flag, its parent group's, its inputs) to the trace. Throws in sense()
// on cycles with cycle % sense_every == sense_at, in control() likewise - after writing its
// outputs, which then must not reach anyone.
class Tracer : public Module {
 public:
  SiElement a{this, "a"};
  SiElement b{this, "b"};
  SoElement oa{this, "a"};
  SoElement ob{this, "b"};
  CiElement c{this, "c"};
  CoElement oc{this, "c"};
  Trace* trace = nullptr;
  uint64_t sense_every = 0, sense_at = 0, control_every = 0, control_at = 0;

  void sense() override {
    std::ostringstream s;
    s << path() << ".sense " << cycle() << " ch=" << sensor_input_changed()
      << " group=" << parent()->sensor_input_changed() << " a=" << a() << " b=" << b();
    trace->push_back(s.str());
    oa.set(2 * a() + b());
    ob.set(b() + 1);
    if (sense_every && cycle() % sense_every == sense_at) throw std::runtime_error("sense fault");
  }
  void control() override {
    std::ostringstream s;
    s << path() << ".control " << cycle() << " ch=" << controller_input_changed()
      << " group=" << parent()->controller_input_changed() << " c=" << c();
    trace->push_back(s.str());
    oc.set(c() + 1);
    if (control_every && cycle() % control_every == control_at) throw std::runtime_error("control fault");
  }
};

// Source of the graph: SO {x, y} changes every second cycle (x) or never after the first (y),
// CO {u} every third.
class Feed : public Module {
 public:
  SoElement x{this, "x"};
  SoElement y{this, "y"};
  CoElement u{this, "u"};
  void sense() override {
    x.set(double(cycle() / 2));
    y.set(7);
  }
  void control() override { u.set(double(cycle() / 3)); }
};

// Control only, and its control() writes an SO element: the sense phase still runs its
// output edge (an edges-only step).
class ControlWritesSo : public Module {
 public:
  CiElement c{this, "c"};
  SoElement s{this, "s"};
  void control() override { s.set(c() * 10); }
};

// Opaque groups: they do something around their children and run them with Group's hooks.
class AroundBoth : public Group {
 public:
  int senses = 0, controls = 0;
  void sense() override {
    ++senses;
    Group::sense();
  }
  void control() override {
    ++controls;
    Group::control();
  }
};
class AroundSense : public Group {
 public:
  int senses = 0;
  void sense() override {
    ++senses;
    Group::sense();
  }
};

enum class Kind { kPlain, kOpaqueBoth, kOpaqueSense };

template <class G>
G& add_group(Group& parent, const std::string& name) {
  return parent.add<G>(name);
}
Group& add_kind(Group& parent, const std::string& name, Kind k) {
  switch (k) {
    case Kind::kOpaqueBoth: return add_group<AroundBoth>(parent, name);
    case Kind::kOpaqueSense: return add_group<AroundSense>(parent, name);
    default: return parent.add_group(name);
  }
}

Tracer& tracer(Group& g, const std::string& name, Trace& t) {
  Tracer& p = g.add<Tracer>(name);
  p.trace = &t;
  return p;
}

// g: feed -> sub -> reader, snk; sub: its interface, src, p, q (mapped edge), k (control
// only), and a nested group `inner` with an interface of its own.
struct Graph {
  Part part{"p"};
  Trace trace;
  Group* sub = nullptr;
  Group* inner = nullptr;
  Graph(Kind sub_kind, Kind inner_kind) {
    LoopConfig lc{std::chrono::milliseconds(1)};
    lc.timing = HookTiming::kAll;
    part.add_loop("l", lc);
    Group& g = part.add_group("g", "l");
    g.add<Feed>("feed");
    sub = &add_kind(g, "sub", sub_kind);
    sub->declare_interface(VectorKind::kSI, {{"x", "", 0, ""}, {"y", "", 0, ""}});
    sub->declare_interface(VectorKind::kSO, {{"out", "", 0, ""}, {"mirror", "", 0, ""}, {"z", "", 0, ""}});
    sub->declare_interface(VectorKind::kCI, {{"c", "", 0, ""}});
    sub->declare_interface(VectorKind::kCO, {{"u", "", 0, ""}});
    sub->add<Feed>("src");
    Tracer& p = tracer(*sub, "p", trace);
    p.sense_every = 5, p.sense_at = 3, p.control_every = 7, p.control_at = 2;
    tracer(*sub, "q", trace);
    sub->add<ControlWritesSo>("k");
    inner = &add_kind(*sub, "inner", inner_kind);
    inner->declare_interface(VectorKind::kSI, {{"a", "", 0, ""}});
    inner->declare_interface(VectorKind::kSO, {{"b", "", 0, ""}});
    Tracer& r = tracer(*inner, "r", trace);
    r.sense_every = 4, r.sense_at = 1;
    inner->connect("self.si.a", "r.si.a");
    inner->connect("r.so.b", "self.so.b");
    sub->connect("self.si.x", "p.si.a");
    sub->connect("src.so.x", "p.si.b");
    sub->connect(EdgeSpec{"p.so", "q.si", {{"a", "b"}, {"b", "a"}}, false, {}});  // permuted
    sub->connect("q.so.a", "self.so.out");
    sub->connect("k.so.s", "self.so.mirror");
    sub->connect("q.so.b", "inner.si.a");
    sub->connect("inner.so.b", "self.so.z");
    sub->connect("self.ci.c", "p.ci.c");
    sub->connect("self.ci.c", "k.ci.c");
    sub->connect("p.co.c", "q.ci.c");
    sub->connect("q.co.c", "self.co.u");
    tracer(g, "reader", trace);
    tracer(g, "snk", trace);
    g.connect("feed.so.x", "sub.si.x");
    g.connect("feed.so.y", "sub.si.y");
    g.connect("sub.so.out", "reader.si.a");
    g.connect("sub.so.z", "reader.si.b");
    g.connect("sub.so.mirror", "snk.si.a");
    g.connect("feed.co.u", "reader.ci.c");
    g.connect("reader.co.c", "sub.ci.c");
    g.connect("sub.co.u", "snk.ci.c");
    part.use_sim_clock(true);
    part.build();
  }
};

const char* const kModules[] = {"g.feed", "g.sub.src", "g.sub.p", "g.sub.q", "g.sub.k", "g.sub.inner.r", "g.reader", "g.snk"};
const char* const kVectors[] = {"si", "so", "ci", "co"};

// What a run leaves behind that the phase rules decide: per module its four vectors, faults
// and timed hook calls.
std::map<std::string, std::string> outcome(Graph& x) {
  std::map<std::string, std::string> out;
  for (const char* path : kModules) {
    const Module& m = x.part.get(path);
    std::ostringstream s;
    for (int k = 0; k < kVectorKinds; ++k) {
      s << kVectors[k] << "=";
      const DataVector& v = m.vec(VectorKind(k));
      for (size_t i = 0; i < v.size(); ++i) s << v[i] << ",";
      s << " ";
    }
    const ModuleStats& st = m.stats();
    s << "faults=" << st.faults << " last=" << st.last_fault << " timed=" << st.sense.timed << "/" << st.control.timed;
    out[path] = s.str();
  }
  for (const Group* g : {x.sub, x.inner}) {
    std::ostringstream s;
    s << "so=";
    for (size_t i = 0; i < g->so().size(); ++i) s << g->so()[i] << ",";
    s << " co=";
    for (size_t i = 0; i < g->co().size(); ++i) s << g->co()[i] << ",";
    s << " faults=" << g->stats().faults << " timed=" << g->stats().sense.timed << "/"
      << g->stats().control.timed;
    out[g->path()] = s.str();
  }
  return out;
}

constexpr uint64_t kCycles = 40;

void expect_same_run(Kind sub_kind, Kind inner_kind) {
  Graph plain(Kind::kPlain, Kind::kPlain), other(sub_kind, inner_kind);
  plain.part.run_cycles(kCycles);
  other.part.run_cycles(kCycles);
  ASSERT_EQ(plain.trace.size(), other.trace.size());
  for (size_t i = 0; i < plain.trace.size(); ++i) ASSERT_EQ(plain.trace[i], other.trace[i]) << "call " << i;
  const auto a = outcome(plain), b = outcome(other);
  for (const auto& [path, text] : a) EXPECT_EQ(text, b.at(path)) << path;
  EXPECT_EQ(plain.part.loop("l")->fault_reports(), other.part.loop("l")->fault_reports());
  EXPECT_LT(other.part.loop("l")->schedule_info().sense_steps, plain.part.loop("l")->schedule_info().sense_steps)
      << "the opaque group is one step of the loop's schedule";
  plain.part.stop();
  other.part.stop();
}

}  // namespace

TEST(GroupAndLoop, AnOpaqueGroupRunsItsChildrenExactlyAsTheLoopDoes) {
  expect_same_run(Kind::kOpaqueBoth, Kind::kPlain);
}

TEST(GroupAndLoop, NestedOpaqueGroupsAndOneOpaqueInOnePhaseOnly) {
  expect_same_run(Kind::kOpaqueBoth, Kind::kOpaqueBoth);
  expect_same_run(Kind::kOpaqueSense, Kind::kOpaqueSense);
  expect_same_run(Kind::kPlain, Kind::kOpaqueBoth);
}

// The rules themselves, on the opaque run (the comparison above holds them for the loop's).
TEST(GroupAndLoop, TheOpaqueRunFollowsThePhaseRules) {
  Graph x(Kind::kOpaqueBoth, Kind::kOpaqueBoth);
  x.part.run_cycles(kCycles);
  auto& sub = static_cast<AroundBoth&>(*x.sub);
  EXPECT_EQ(sub.senses, int(kCycles));
  EXPECT_EQ(sub.controls, int(kCycles));
  EXPECT_EQ(static_cast<AroundBoth&>(*x.inner).senses, int(kCycles));
  const Module& p = x.part.get("g.sub.p");
  EXPECT_EQ(p.stats().faults, 8u + 6u) << "sense: cycles 3, 8, .., 38; control: 2, 9, .., 37";
  EXPECT_EQ(p.stats().last_fault, "sense fault") << "cycle 38";
  EXPECT_EQ(p.stats().sense.timed, kCycles) << "a hook that faults is timed too";
  EXPECT_EQ(x.part.get("g.sub.inner.r").stats().faults, 10u);
  const Module& k = x.part.get("g.sub.k");
  EXPECT_EQ(k.stats().sense.timed, 0u) << "no sense(): neither called nor timed";
  EXPECT_EQ(k.stats().control.timed, kCycles);
  EXPECT_EQ(x.sub->stats().sense.timed + x.sub->stats().control.timed, 0u) << "a group's time is its children's";
  // p's outputs are held on the cycles its sense() faults (it wrote them, then threw): q
  // sees nothing new then, and keeps p's last good values
  for (const std::string& line : x.trace) {
    std::istringstream in(line);
    std::string what;
    uint64_t cycle = 0;
    in >> what >> cycle;
    if (what == "g.sub.q.sense" && cycle % 5 == 3) {
      EXPECT_NE(line.find(" ch=0 "), std::string::npos) << line;
    }
    if (what == "g.sub.p.sense" && cycle > 0) {
      // p's SI: feed.so.x (a new value every second cycle) through sub's self.si, src.so.x likewise
      const bool expect_new = cycle % 2 == 0;
      EXPECT_NE(line.find(expect_new ? " ch=1 group=1 " : " ch=0 group=0 "), std::string::npos) << line;
    }
  }
  // values: feed.so.x = 39 / 2 = 19 in the last cycle (38 faulted in p, 39 did not)
  EXPECT_EQ(x.part.get("g.sub.p").so()[0], 2.0 * 19 + 19);
  EXPECT_EQ(x.part.get("g.sub.k").so()[0], 10 * x.part.get("g.sub.k").ci()[0]);
  x.part.stop();
}

TEST(Fault, CountsArePerPartWhenTwoPartsShareAProcess) {
  Graph one(Kind::kOpaqueBoth, Kind::kPlain), two(Kind::kPlain, Kind::kPlain);
  static_cast<Tracer&>(two.part.get("g.sub.p")).sense_every = 0;  // part two: nothing faults
  static_cast<Tracer&>(two.part.get("g.sub.p")).control_every = 0;
  static_cast<Tracer&>(two.part.get("g.sub.inner.r")).sense_every = 0;
  one.part.run_cycles(kCycles);
  two.part.run_cycles(10);
  EXPECT_EQ(one.part.get("g.sub.p").stats().faults, 14u);
  EXPECT_EQ(one.part.get("g.sub.inner.r").stats().faults, 10u);
  EXPECT_EQ(two.part.get("g.sub.p").stats().faults, 0u);
  EXPECT_EQ(two.part.get("g.sub.inner.r").stats().faults, 0u);
  EXPECT_GT(one.part.loop("l")->fault_reports(), 0u);
  EXPECT_EQ(two.part.loop("l")->fault_reports(), 0u) << "part two counts part one's faults";
  one.part.stop();
  two.part.stop();
}
