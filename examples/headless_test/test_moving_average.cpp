// A headless test of example.MovingAverage (examples/filter_module): the part is built in
// code, a mock sensor stands in for the hardware, and the simulated clock runs it. Under
// the simulated clock everything runs in the test's thread, in virtual time: 100 ms of
// a 5 ms loop are exactly 20 cycles at 0, 5, ..., 95 ms, every run gives the same values,
// and nothing sleeps (the whole file runs in milliseconds).
#include <gtest/gtest.h>

#include <vector>

#include "mca/part.h"
#include "moving_average.h"

using std::chrono::milliseconds;

namespace {

// The mock sensor: a value known in advance for every cycle, so that the test can predict
// each output of the filter. A ramp (the cycle number) or a step (0, then 1 from step_at).
class MockSensor : public mca::Module {
 public:
  mca::SoElement value{this, "value"};
  enum class Shape { kRamp, kStep } shape = Shape::kRamp;
  mca::Duration step_at{0};
  void sense() override {
    if (shape == Shape::kRamp) value.set(double(cycle()));
    else value.set(now() >= step_at ? 1.0 : 0.0);
  }
};

// One loop of 5 ms with a group `g`: sensor.so.value -> filter.si.in (a sense edge: the
// sensor runs first, the filter sees its value in the same cycle).
struct FilterPart {
  mca::Part part{"headless"};
  MockSensor* sensor;
  example::MovingAverage* filter;
  FilterPart() {
    part.add_loop("fast", mca::LoopConfig{milliseconds(5)});
    mca::Group& g = part.add_group("g", "fast");
    sensor = &g.add<MockSensor>("sensor");
    filter = &g.add<example::MovingAverage>("filter");
    g.connect("sensor.so.value", "filter.si.in");
    part.use_sim_clock(true);
  }
};

// One row per cycle, from an observer: when the cycle ran and the values it ended with.
struct Row {
  uint64_t cycle;
  mca::TimePoint time;
  double in, out;
};
std::vector<Row> drain(mca::Observer& obs) {
  std::vector<Row> rows;
  while (std::optional<mca::Sample> s = obs.pop()) rows.push_back({s->cycle, s->time, s->values[0], s->values[1]});
  return rows;
}

}  // namespace

TEST(MovingAverage, StepRisesOverTheWindowInVirtualTime) {
  FilterPart t;
  t.sensor->shape = MockSensor::Shape::kStep;
  t.sensor->step_at = milliseconds(50);
  mca::Status set = t.part.set_parameter("g.filter.window", "4");  // before start: applied at once
  ASSERT_TRUE(set.ok()) << set.message();
  mca::Observer& obs = t.part.observe("fast", {"g.sensor.so.value", "g.filter.so.out"});
  t.part.start();
  t.part.run_for(milliseconds(100));
  t.part.stop();

  const std::vector<Row> rows = drain(obs);
  ASSERT_EQ(rows.size(), 20u);  // 100 ms / 5 ms, exactly
  for (uint64_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k].cycle, k);
    EXPECT_EQ(rows[k].time, milliseconds(5 * k)) << "cycle " << k;
  }
  // The step arrives in cycle 10 (t = 50 ms); the mean of the last 4 samples then takes
  // 4 cycles to reach 1: 1/4, 2/4, 3/4, 1.
  const std::vector<double> expected = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.25, 0.5, 0.75, 1, 1, 1, 1, 1, 1, 1};
  for (size_t k = 0; k < rows.size(); ++k) EXPECT_DOUBLE_EQ(rows[k].out, expected[k]) << "cycle " << k;
}

TEST(MovingAverage, WindowChangeWhileRunningLandsOnTheNextCycle) {
  FilterPart t;  // ramp: the sensor reads 0, 1, 2, ... so the mean of the last w samples is k - (w - 1) / 2
  mca::Observer& obs = t.part.observe("fast", {"g.sensor.so.value", "g.filter.so.out"});
  t.part.start();
  t.part.run_for(milliseconds(100));  // cycles 0..19 with the default window of 10
  // While running, a change is queued and applied by the loop between two cycles.
  mca::Status set = t.part.set_parameter("g.filter.window", "4");
  ASSERT_TRUE(set.ok()) << set.message();
  EXPECT_EQ(t.filter->window(), 10) << "not yet: the next cycle boundary applies it";
  t.part.run_for(milliseconds(20));  // cycles 20..23
  t.part.stop();

  const std::vector<Row> rows = drain(obs);
  ASSERT_EQ(rows.size(), 24u);
  EXPECT_DOUBLE_EQ(rows[5].out, 2.5);     // fewer than 10 samples so far: mean of 0..5
  EXPECT_DOUBLE_EQ(rows[19].out, 14.5);   // window 10: mean of 10..19
  EXPECT_DOUBLE_EQ(rows[20].out, 18.5);   // window 4 from cycle 20 on: mean of 17..20
  EXPECT_DOUBLE_EQ(rows[23].out, 21.5);
  EXPECT_EQ(t.filter->window(), 4);
}

TEST(MovingAverage, WindowOutsideItsBoundsIsRefused) {
  FilterPart t;
  mca::Status low = t.part.set_parameter("g.filter.window", "0");
  EXPECT_FALSE(low.ok());
  EXPECT_NE(low.message().find("below the minimum 1"), std::string::npos) << low.message();
  mca::Status high = t.part.set_parameter("g.filter.window", "101");
  EXPECT_FALSE(high.ok());
  EXPECT_NE(high.message().find("above the maximum 100"), std::string::npos) << high.message();
  mca::Status top = t.part.set_parameter("g.filter.window", "100");
  EXPECT_TRUE(top.ok()) << top.message();
}
