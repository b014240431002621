// DataVector, Parameter<T>, EnumParameter, durations, the latency histogram, endpoints.
#include <gtest/gtest.h>

#include "support/status_assert.h"

#include <algorithm>
#include <random>

#include "mca/edge.h"
#include "mca/module.h"
#include "mca/stats.h"

using namespace mca;

TEST(DataVector, NamedElementsDefaultsAndChangedFlag) {
  DataVector v;
  v.declare({{"x", "m", 1.5, "pos"}, {"y", "m", -2.0, ""}});
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], 1.5);
  EXPECT_EQ(v[1], -2.0);
  EXPECT_EQ(*v.find("y"), 1u);
  EXPECT_FALSE(v.find("z").has_value());
  EXPECT_EQ(v.names(), "x, y");
  EXPECT_FALSE(v.changed());
  v.set(0, 1.5);  // same value: not a change
  EXPECT_FALSE(v.changed());
  v.set(0, 2.5);
  EXPECT_TRUE(v.changed());
  v.clear_changed();
  v.set(1, std::nan(""));
  EXPECT_TRUE(v.changed()) << "NaN always counts as new";
  EXPECT_THROW(v.add({"x", "", 0, ""}), std::invalid_argument);
  v.freeze();
  EXPECT_THROW(v.add({"w", "", 0, ""}), std::logic_error);
  v.reset_to_defaults();
  EXPECT_EQ(v[0], 1.5);
}

namespace {
class WithParams : public Module {
 public:
  enum class Mode { kA = 3, kB = 7 };
  Parameter<double> gain{this, "gain", 2.0, ParamInfo().range(0, 10).unit("1/s").runtime()};
  Parameter<int> count{this, "count", 3, ParamInfo().min(1)};
  Parameter<bool> flag{this, "flag", false};
  Parameter<std::string> label{this, "label", "abc"};
  EnumParameter<Mode> mode{this, "mode", Mode::kA, {{"a", Mode::kA}, {"b", Mode::kB}}};
};
}  // namespace

TEST(Parameter, ParsesValidatesAndApplies) {
  WithParams m;
  ASSERT_EQ(m.parameters().size(), 5u);
  EXPECT_EQ(m.find_parameter("gain"), &m.gain);
  EXPECT_EQ(m.gain(), 2.0);
  EXPECT_TRUE(m.gain.is_runtime());
  EXPECT_FALSE(m.count.is_runtime());
  EXPECT_TRUE(mca::test::is_ok(m.gain.set_text("4.25")));
  EXPECT_EQ(m.gain(), 4.25);
  EXPECT_EQ(m.gain.version(), 1u);
  EXPECT_NE(m.gain.set_text("11").message().find("above the maximum 10 1/s"), std::string::npos);
  EXPECT_NE(m.gain.set_text("-1").message().find("below the minimum 0"), std::string::npos);
  EXPECT_NE(m.gain.set_text("fast").message().find("expects a finite number"), std::string::npos);
  EXPECT_NE(m.gain.set_text("inf").message().find("expects a finite number"), std::string::npos);
  EXPECT_EQ(m.gain(), 4.25) << "rejected values leave the parameter alone";
  EXPECT_NE(m.count.set_text("2.5").message().find("expects an integer"), std::string::npos);
  EXPECT_NE(m.count.set_text("0").message().find("below the minimum 1"), std::string::npos);
  EXPECT_TRUE(mca::test::is_ok(m.count.set_text("12")));
  EXPECT_EQ(m.count(), 12);
  EXPECT_TRUE(mca::test::is_ok(m.flag.set_text("yes")));
  EXPECT_TRUE(m.flag());
  EXPECT_NE(m.flag.set_text("maybe").message().find("expects a boolean"), std::string::npos);
  EXPECT_TRUE(mca::test::is_ok(m.label.set_text("hello world")));
  EXPECT_EQ(m.label(), "hello world");
  EXPECT_TRUE(mca::test::is_ok(m.mode.set_text("b")));
  EXPECT_EQ(m.mode(), WithParams::Mode::kB);
  EXPECT_EQ(m.mode.value_text(), "b");
  EXPECT_NE(m.mode.set_text("c").message().find("one of: a, b"), std::string::npos);
  EXPECT_EQ(m.gain.constraint_text(), "[0, 10]");
  EXPECT_EQ(m.gain.default_text(), "2");
}

TEST(Duration, ParsesUnitsAndRejectsBareNumbers) {
  EXPECT_EQ(parse_duration("5ms"), std::chrono::milliseconds(5));
  EXPECT_EQ(parse_duration("33 ms"), std::chrono::milliseconds(33));
  EXPECT_EQ(parse_duration("1.5s"), std::chrono::milliseconds(1500));
  EXPECT_EQ(parse_duration("200us"), std::chrono::microseconds(200));
  EXPECT_EQ(parse_duration("2min"), std::chrono::seconds(120));
  EXPECT_THROW(parse_duration("5"), std::invalid_argument);
  EXPECT_THROW(parse_duration("5 parsecs"), std::invalid_argument);
  EXPECT_THROW(parse_duration("-1s"), std::invalid_argument);
  EXPECT_THROW(parse_duration(""), std::invalid_argument);
}

TEST(LatencyHistogram, QuantilesWithinBucketResolution) {
  LatencyHistogram h;
  std::vector<int64_t> v;
  std::mt19937 rng(1);
  std::lognormal_distribution<double> d(10.0, 1.0);  // around 22 us
  for (int i = 0; i < 20000; ++i) {
    int64_t x = int64_t(d(rng));
    v.push_back(x);
    h.record(x);
  }
  std::sort(v.begin(), v.end());
  for (double q : {0.5, 0.9, 0.99}) {
    double exact = double(v[size_t(q * double(v.size())) - 1]);
    double got = double(h.quantile(q));
    EXPECT_NEAR(got, exact, exact * 0.035) << "q=" << q;
  }
  EXPECT_EQ(h.max(), v.back());
  EXPECT_EQ(h.count(), 20000u);
  EXPECT_EQ(h.quantile(1.0), v.back());
}

TEST(LatencyHistogram, SinceIsTheWindowAfterACopy) {
  LatencyHistogram h;
  for (int i = 0; i < 100; ++i) h.record(5000000);  // a slow start-up: 5 ms each
  const LatencyHistogram before = h;
  std::vector<int64_t> v;
  for (int i = 1; i <= 1000; ++i) {
    v.push_back(1000 * i);  // 1 us .. 1 ms
    h.record(v.back());
  }
  const LatencyHistogram w = h.since(before);
  EXPECT_EQ(w.count(), 1000u);
  for (double q : {0.5, 0.99}) {
    const double exact = double(v[size_t(q * 1000) - 1]);
    EXPECT_NEAR(double(w.quantile(q)), exact, exact * 0.035) << "q=" << q;
  }
  EXPECT_GE(w.max(), 1000000);  // the bucket of 1 ms, not the 5 ms of the start-up
  EXPECT_LT(w.max(), 1040000);
  EXPECT_NEAR(w.mean(), 500500.0, 1.0);
  EXPECT_EQ(h.since(h).count(), 0u);
}

TEST(Endpoint, ParsesAllForms) {
  Endpoint a = parse_endpoint("g.m.so", {});
  EXPECT_EQ(a.path, (std::vector<std::string>{"g", "m"}));
  EXPECT_EQ(a.kind, VectorKind::kSO);
  EXPECT_FALSE(a.has_selection);
  Endpoint b = parse_endpoint("m.ci.target", {});
  EXPECT_EQ(b.kind, VectorKind::kCI);
  EXPECT_EQ(b.items, (std::vector<std::string>{"target"}));
  Endpoint c = parse_endpoint(" m.so[0:4, x, 7] ", {});
  EXPECT_EQ(c.items, (std::vector<std::string>{"0:4", "x", "7"}));
  Endpoint d = parse_endpoint("self.si", {});
  EXPECT_EQ(d.path, (std::vector<std::string>{"self"}));
  EXPECT_THROW(parse_endpoint("m.x", {}), ConfigError);
  EXPECT_THROW(parse_endpoint("m..so", {}), ConfigError);
  EXPECT_THROW(parse_endpoint("m.so[0:2", {}), ConfigError);
  EXPECT_THROW(parse_endpoint("g.self.so", {}), ConfigError);
}

TEST(Mailbox, ReaderGetsNewestCompleteValues) {
  Mailbox mb(3);
  EXPECT_EQ(mb.take(), nullptr);
  for (int round = 0; round < 5; ++round) {
    double* w = mb.write_buffer();
    for (int i = 0; i < 3; ++i) w[i] = round * 10 + i;
    mb.publish();
  }
  const double* r = mb.take();
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r[0], 40);
  EXPECT_EQ(r[2], 42);
  EXPECT_EQ(mb.take(), nullptr) << "nothing new since the last take";
}
