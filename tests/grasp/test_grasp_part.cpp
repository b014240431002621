// The grasp part end to end on the simulated clock: from a 6 mm finger positioning error the
// grasp error falls below 1 mm within 2 s and the controller holds; with the object removed it
// fails without crashing; errors either way are corrected in few steps; the output a person
// reads.
#include <gtest/gtest.h>

#include "support/status_assert.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "support/source_path.h"
#include "mca/config.h"

using namespace mca;
namespace fs = std::filesystem;

namespace {
std::unique_ptr<Part> grasp_part(std::vector<std::string> sets, const fs::path& out) {
  LoadOptions o;
  o.sets = std::move(sets);
  o.sets.push_back("vision.overlay.output_dir=" + (out / "ov").string());
  o.sets.push_back("hand.heatmap.output_dir=" + (out / "hm").string());
  auto part = load_part(mca::test::source_path("config/grasp_part.yaml"), o);
  part->use_sim_clock(true);
  return part;
}
double so(const Part& p, const std::string& module, const std::string& element) {
  const Module& m = p.get(module);
  auto i = m.so().find(element);
  EXPECT_TRUE(i.has_value()) << element;
  return m.so()[*i];
}
struct Tmp {
  fs::path dir = fs::temp_directory_path() / ("mca_grasp_" + std::to_string(getpid()) + "_" + std::to_string(n()++));
  Tmp() { fs::create_directories(dir); }
  ~Tmp() { fs::remove_all(dir); }
  static int& n() {
    static int k = 0;
    return k;
  }
};
}  // namespace

TEST(GraspPart, SixMillimetreErrorIsCorrectedBelowOneWithinTwoSeconds) {
  Tmp t;
  auto part = grasp_part({"hand.gripper.error_u_mm=6.0"}, t.dir);
  Observer& obs = part->observe("hand", {"hand.controller.so.state", "hand.controller.so.grasp_error", "hand.gripper.so.true_error"}, 1 << 12);
  part->start();
  part->run_for(std::chrono::seconds(2));
  // the trace: first measured error near 6 mm, then below 1 mm, in 'hold' (state 5) by 2 s
  double first_error = -1, hold_time = -1, true_error = -1;
  while (std::optional<Sample> s = obs.pop()) {
    const SampleValues& v = s->values;
    if (first_error < 0 && v[1] > 0) first_error = v[1];
    if (hold_time < 0 && v[0] == 5) hold_time = to_seconds(s->time);
    true_error = v[2];
  }
  std::cout << "[ figures  ] first measured error " << first_error << " mm, hold at " << hold_time
            << " s, true error " << true_error << " mm\n";
  EXPECT_GT(first_error, 4.0) << "the 6 mm error is seen";
  EXPECT_GT(hold_time, 0.0);
  EXPECT_LT(hold_time, 2.0);
  EXPECT_EQ(so(*part, "hand.controller", "state"), 5.0) << "hold";
  EXPECT_LT(so(*part, "hand.controller", "grasp_error"), 1.0);
  EXPECT_GE(so(*part, "hand.controller", "grasp_error"), 0.0);
  EXPECT_LT(true_error, 1.0) << "and the fingers really sit on the planned points";
  EXPECT_GE(so(*part, "hand.controller", "corrections"), 1.0);
  EXPECT_GT(so(*part, "hand.features0", "force"), 2.0) << "holding with about the target force";
  part->run_for(std::chrono::seconds(1));
  EXPECT_EQ(so(*part, "hand.controller", "state"), 5.0) << "still holding";
  part->stop();
  EXPECT_TRUE(fs::exists(t.dir / "hm" / "tactile_last.png"));
  EXPECT_TRUE(fs::exists(t.dir / "ov" / "overlay_last.png"));
}

// Positioning errors either way along the object: each is measured and corrected in bounded
// steps (max_step_mm 4) to hold within 2 s. A measurement that follows the contact needs one
// step per 4 mm and at most one more; one that snaps to a few values the cells allow corrects
// back and forth.
// One part per error, each its own test (ctest runs them side by side): both directions along
// the object, small and beyond one bounded step (about 4 mm at the pad)
class GraspPartError : public ::testing::TestWithParam<double> {};

TEST_P(GraspPartError, ErrorsEitherWayAlongTheObjectHoldWithinTwoSecondsInFewSteps) {
  const double error = GetParam();
  Tmp t;
  auto part = grasp_part({"hand.gripper.error_u_mm=" + std::to_string(error)}, t.dir);
  part->start();
  part->run_for(std::chrono::seconds(2));
  const double corrections = so(*part, "hand.controller", "corrections");
  std::cout << "[ figures  ] error " << error << " mm: state " << so(*part, "hand.controller", "state") << " after " << corrections
            << " correction(s), true error " << so(*part, "hand.gripper", "true_error") << " mm\n";
  EXPECT_EQ(so(*part, "hand.controller", "state"), 5.0) << "hold, error " << error << " mm";
  EXPECT_LT(so(*part, "hand.gripper", "true_error"), 1.0) << "error " << error << " mm";
  EXPECT_LE(corrections, std::ceil(std::abs(error) / 4.0) + 1) << "error " << error << " mm";
  part->stop();
}
INSTANTIATE_TEST_SUITE_P(GraspPart, GraspPartError, ::testing::Values(-6.0, -2.0, 1.0, 5.0));

TEST(GraspPart, WithoutTheObjectItFailsCleanly) {
  Tmp t;
  auto part = grasp_part({"hand.gripper.object_present=false"}, t.dir);
  part->start();
  part->run_for(std::chrono::seconds(2));
  EXPECT_EQ(so(*part, "hand.controller", "state"), 6.0) << "fail";
  EXPECT_EQ(so(*part, "hand.gripper", "contact"), 0.0);
  EXPECT_NEAR(so(*part, "hand.gripper", "opening"), 110.0, 1e-6) << "opened again";
  part->run_for(std::chrono::seconds(1));
  part->stop();
  for (const char* m : {"hand.controller", "hand.matcher", "hand.gripper"}) EXPECT_EQ(part->get(m).stats().faults, 0u) << m;
}

TEST(GraspPart, ObjectRemovedWhileHoldingFails) {
  Tmp t;
  auto part = grasp_part({}, t.dir);
  part->start();
  part->run_for(std::chrono::seconds(2));
  ASSERT_EQ(so(*part, "hand.controller", "state"), 5.0);
  ASSERT_TRUE(mca::test::is_ok(part->set_parameter("hand.gripper.object_present", "false")));
  part->run_for(std::chrono::milliseconds(200));
  EXPECT_EQ(so(*part, "hand.controller", "state"), 6.0);
  part->stop();
}

TEST(GraspPart, ReportsTableOneFeaturesAndTheErrorTrace) {
  Tmp t;
  auto part = grasp_part({}, t.dir);
  part->start();
  part->run_for(std::chrono::seconds(2));
  part->stop();
  std::ostringstream out;
  std::function<void(const Module&)> all = [&](const Module& m) {
    m.report(out);
    if (auto* g = dynamic_cast<const Group*>(&m))
      for (auto& c : g->children()) all(*c);
  };
  all(part->root());
  std::string r = out.str();
  EXPECT_NE(r.find("(paper Table 1)"), std::string::npos) << r;
  EXPECT_NE(r.find("grasp controller ended in 'hold'"), std::string::npos) << r;
  EXPECT_NE(r.find("grasp error over time"), std::string::npos) << r;
  EXPECT_NE(r.find("tactile features"), std::string::npos) << r;
  EXPECT_NE(r.find("hand.gripper: ground truth: 3-D planning error"), std::string::npos) << r;
  EXPECT_NE(r.find("true contact error at the first contact"), std::string::npos) << r;
}

// Sensor loss while holding: the controller reports sensor_lost (7), keeps the grip exactly as
// it was (does not open, does not correct) and goes back to holding when fresh data returns.
TEST(GraspPart, InvalidTactileDataWhileHoldingKeepsTheGripAndResumes) {
  Tmp t;
  auto part = grasp_part({}, t.dir);
  part->start();
  part->run_for(std::chrono::seconds(2));
  ASSERT_EQ(so(*part, "hand.controller", "state"), 5.0) << "hold";
  const Module& c = part->get("hand.controller");
  auto co = [&](const char* e) { return c.co()[*c.co().find(e)]; };
  const double opening = co("opening"), pu = co("pos_u"), pv = co("pos_v"), measure = co("measure");
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.controller.si.tactile_valid", 0.0)));
  part->run_for(std::chrono::milliseconds(500));
  EXPECT_EQ(so(*part, "hand.controller", "state"), 7.0) << "sensor_lost";
  EXPECT_EQ(co("opening"), opening) << "the grip is kept, not opened";
  EXPECT_EQ(co("pos_u"), pu);
  EXPECT_EQ(co("pos_v"), pv);
  EXPECT_EQ(co("measure"), measure) << "no measurement, no correction";
  EXPECT_EQ(so(*part, "hand.controller", "sensor_losses"), 1.0);
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.controller.si.tactile_valid", 1.0)));
  part->run_for(std::chrono::milliseconds(200));
  EXPECT_EQ(so(*part, "hand.controller", "state"), 5.0) << "holding again";
  part->stop();
}

// An invalid gripper (gripper_valid = 0: its state stale, a fault, its safe state) is treated
// like sensor loss: no new motion on stale state, and holding again once it is valid.
TEST(GraspPart, InvalidGripperWhileHoldingSendsNoNewMotionAndResumes) {
  Tmp t;
  auto part = grasp_part({}, t.dir);
  part->start();
  part->run_for(std::chrono::seconds(2));
  ASSERT_EQ(so(*part, "hand.controller", "state"), 5.0) << "hold";
  const Module& c = part->get("hand.controller");
  auto co = [&](const char* e) { return c.co()[*c.co().find(e)]; };
  const double opening = co("opening"), measure = co("measure");
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.controller.si.gripper_valid", 0.0)));
  part->run_for(std::chrono::milliseconds(500));
  EXPECT_EQ(so(*part, "hand.controller", "state"), 7.0) << "sensor_lost";
  EXPECT_EQ(co("opening"), opening) << "no new motion";
  EXPECT_EQ(co("measure"), measure);
  EXPECT_EQ(so(*part, "hand.controller", "sensor_losses"), 1.0);
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.controller.si.gripper_valid", 1.0)));
  part->run_for(std::chrono::milliseconds(200));
  EXPECT_EQ(so(*part, "hand.controller", "state"), 5.0) << "holding again";
  part->stop();
}

// A gripper that cannot be moved along the object (can_position false, as on a robot without
// an arm driver): the 6 mm error is measured, not corrected, and the grasp fails (opens).
TEST(GraspPart, WithoutPositioningAnErrorBeyondTheToleranceFails) {
  Tmp t;
  auto part = grasp_part({"hand.gripper.error_u_mm=6.0", "hand.controller.can_position=false"}, t.dir);
  part->start();
  part->run_for(std::chrono::seconds(3));
  EXPECT_EQ(so(*part, "hand.controller", "state"), 6.0) << "fail";
  EXPECT_EQ(so(*part, "hand.controller", "corrections"), 0.0);
  EXPECT_GT(so(*part, "hand.controller", "grasp_error"), 1.0);
  EXPECT_NEAR(so(*part, "hand.gripper", "opening"), 110.0, 1e-6) << "opened";
  part->stop();
}

#include <thread>

#include "mca/registry.h"
#include "tactile/dsacon_sim.h"

namespace {
// tactile.Dsacon32 against the controller simulator -> tactile.Features -> grasp.Controller,
// with the driver's `valid` wired to the controller. The loop runs on the simulated clock in
// this thread in step with real time (as the driver tests do); the I/O thread in real time.
struct DsaconGrasp {
  Part part{"t"};
  Module* driver;
  Module* controller;
  explicit DsaconGrasp(const std::string& address) {
    part.add_loop("hand", LoopConfig{std::chrono::milliseconds(5)});
    Group& g = part.add_group("hand", "hand");
    auto make = [&](const char* name, const char* type) -> Module& {
      return g.add(name, Registry::instance().find_module(type)->make(), type);
    };
    driver = &make("tactile", "tactile.Dsacon32");
    make("features0", "tactile.Features");
    make("features1", "tactile.Features");
    controller = &make("controller", "grasp.Controller");
    g.connect("tactile.so[0:56]", "features0.si");
    g.connect("tactile.so[56:112]", "features1.si");
    g.connect("features0.so[force, contact]", "controller.si[force0, contact0]");
    g.connect("features1.so[force, contact]", "controller.si[force1, contact1]");
    g.connect("tactile.so.valid", "controller.si.tactile_valid");
    part.set_initial_parameter("hand.tactile.address", address);
    part.set_initial_parameter("hand.tactile.timeout_ms", "300");
    part.set_initial_parameter("hand.tactile.backoff_ms", "20");
    part.set_initial_parameter("hand.tactile.max_frame_age", "100");
    part.use_sim_clock(true);
    part.build();
  }
  double so(const Module* m, const char* e) const { return m->so()[*m->so().find(e)]; }
  double co(const char* e) const { return controller->co()[*controller->co().find(e)]; }
  template <class P>
  bool run_until(P pred, int ms = 8000) {
    if (!part.running()) part.start();
    for (int t = 0; t < ms; t += 10) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      part.run_for(std::chrono::milliseconds(10));
      if (pred()) return true;
    }
    return pred();
  }
};

void sensor_loss_and_return(mca::tactile::Fault fault) {
  using namespace mca::tactile;
  SimulatorConfig c;
  c.force_n = 3.0;
  c.silence_ms = 2000;
  Dsacon32Simulator sim(c);
  sim.start();
  DsaconGrasp rig(sim.address());
  rig.part.start();
  // a plan (as the vision loop would send it): the controller approaches and finds contact
  ASSERT_TRUE(mca::test::is_ok(rig.part.set_value("hand.controller.si.plan_ok", 2)));
  ASSERT_TRUE(mca::test::is_ok(rig.part.set_value("hand.controller.si.width", 0.05)));
  ASSERT_TRUE(rig.run_until([&] { return rig.so(rig.controller, "state") == 3; }))
      << "verify expected; state " << rig.so(rig.controller, "state") << ", valid " << rig.so(rig.driver, "valid");
  sim.set_fault(fault, 1);
  ASSERT_TRUE(rig.run_until([&] { return rig.so(rig.controller, "state") == 7; })) << "sensor_lost expected";
  const double opening = rig.co("opening");
  double moved = 0;
  int lost_cycles = 0;
  auto watch = [&] {
    if (rig.so(rig.controller, "state") != 7) return true;
    moved = std::max(moved, std::abs(rig.co("opening") - opening));
    ++lost_cycles;
    return false;
  };
  // while the fault lasts no data can come back (a disconnect drops every connection before its
  // first frame, the silence lasts 2 s): watch the grip for 10 steps of the hand loop, as
  // fast as they run (no data can arrive whenever they do)
  for (int i = 0; i < 10; ++i) {
    rig.part.run_for(std::chrono::milliseconds(10));
    if (watch()) break;
  }
  EXPECT_EQ(lost_cycles, 10) << "the sensor stays lost while the fault lasts";
  sim.set_fault(Fault::kNone, 1);
  ASSERT_TRUE(rig.run_until(watch)) << "resumes when data returns";
  EXPECT_EQ(moved, 0.0) << "the grip was neither released nor squeezed while the sensor was lost";
  EXPECT_EQ(rig.so(rig.driver, "valid"), 1.0);
  EXPECT_NE(rig.so(rig.controller, "state"), 6.0) << "not fail";
  EXPECT_GE(rig.so(rig.controller, "sensor_losses"), 1.0);
  rig.part.stop();
  sim.stop();
}
}  // namespace

TEST(GraspDsacon, SilenceIsSensorLossAndTheControllerResumes) { sensor_loss_and_return(mca::tactile::Fault::kSilence); }
TEST(GraspDsacon, DisconnectIsSensorLossAndTheControllerResumes) { sensor_loss_and_return(mca::tactile::Fault::kDisconnect); }
