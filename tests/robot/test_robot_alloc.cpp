// The robot part's loops allocate nothing with every real driver running: the unmodified
// config/grasp_robot.yaml (two vision.Camera, tactile.Dsacon32, gripper.Wsg50 and the vision,
// tactile and grasp modules) on the real clock against tools/robot_sim on loopback. Each
// loop's own thread counts: a tap (it runs on the loop's thread after every cycle) waits until
// its loop's drivers deliver, then counts every allocation on that thread - the modules, the
// edges, the loop's waits - over a fixed number of cycles, and signals the test when done.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <vector>

#include "../dds/child.h"
#include "mca/config.h"
#include "mca/part.h"
#include "support/alloc_counter.h"
#include "support/slowdown.h"
#include "support/source_path.h"

using namespace mca;
using namespace std::chrono_literals;
using mca::test::Child;

namespace {

// The vision part's plan for config/scenes/two_objects.yaml: where the arm holds the fingers.
const char* kPlan = "0.0353,-0.0154,0.6872,-0.0490,0.0118,0.6676";

struct Signal {
  std::mutex m;
  std::condition_variable cv;
  int done = 0;
};

// Counts the allocations of its loop's thread over `cycles` cycles, once every element of
// `healthy` has been 1 for 20 cycles in a row (the drivers connected and delivering).
class CountingTap : public Tap {
 public:
  CountingTap(const Part& p, std::vector<std::string> healthy, std::vector<std::string> progress, uint64_t cycles, Signal& s)
      : cycles_(cycles), signal_(s), names_(progress) {
    for (const auto& e : healthy) healthy_.push_back(p.element(e));
    for (const auto& e : progress) progress_.push_back(p.element(e));
    before_.resize(progress_.size()), after_.resize(progress_.size());
  }
  void capture(const CycleContext&) override {
    if (phase_ == kDone) return;
    bool ok = true;
    for (const double* v : healthy_) ok &= *v == 1.0;
    if (phase_ == kWarming) {
      warm_ = ok ? warm_ + 1 : 0;
      if (warm_ < 20) return;
      for (size_t i = 0; i < progress_.size(); ++i) before_[i] = *progress_[i];
      phase_ = kCounting;
      test::start_counting_allocations();  // from here on: every allocation of this thread
      return;
    }
    if (!ok) ++unhealthy_;
    if (++counted_ < cycles_) return;
    allocations_ = test::stop_counting_allocations();
    for (size_t i = 0; i < progress_.size(); ++i) after_[i] = *progress_[i];
    phase_ = kDone;
    std::lock_guard<std::mutex> lk(signal_.m);
    ++signal_.done;
    signal_.cv.notify_all();
  }
  // Read after the signal (its mutex orders them after the loop thread's writes).
  bool finished() const { return phase_ == kDone; }
  uint64_t allocations() const { return allocations_; }
  uint64_t counted() const { return counted_; }
  uint64_t unhealthy() const { return unhealthy_; }
  double advanced(size_t i) const { return after_[i] - before_[i]; }
  const std::string& name(size_t i) const { return names_[i]; }
  size_t progress_count() const { return names_.size(); }

 private:
  enum Phase { kWarming, kCounting, kDone };
  std::vector<const double*> healthy_, progress_;
  std::vector<double> before_, after_;
  uint64_t cycles_, counted_ = 0, warm_ = 0, unhealthy_ = 0, allocations_ = 0;
  Phase phase_ = kWarming;
  Signal& signal_;
  std::vector<std::string> names_;
};

std::string after(const std::string& text, const std::string& key) {
  const size_t at = text.find(key);
  if (at == std::string::npos) return "";
  return text.substr(at + key.size(), text.find('\n', at) - at - key.size());
}

}  // namespace

TEST(RobotAllocation, LoopsWithTwoCamerasTheDsacon32AndTheWsg50AllocateNothing) {
  Child robot({MCA_ROBOT_SIM, "--scene", "config/scenes/two_objects.yaml", "--rig", "config/calib/sim_rig.yaml", "--grasp", kPlan,
               "--left-port", "0", "--right-port", "0", "--wsg-port", "0", "--dsacon-port", "0"});
  ASSERT_TRUE(robot.wait_for("robot_sim: ready", 60s, true)) << robot.out() << robot.err();
  const std::string o = robot.out();
  LoadOptions opt;
  opt.sets = {"vision.cam_left.source=" + after(o, "left camera: "), "vision.cam_right.source=" + after(o, "right camera: "),
              "hand.gripper.address=" + after(o, "wsg50: "), "hand.tactile.address=" + after(o, "dsacon32: "),
              "vision.overlay.every_n=0", "hand.heatmap.every_n=0"};
  // A sanitizer build runs robot_sim's rendering and the vision loop several times slower, and
  // beside other tests its frames were older than 600 ms when taken for minutes on end: there
  // the frame age that still counts as valid is 1 s per unit of slowdown (the counts asserted
  // are the same).
  const std::string max_age = std::to_string(test::kSlowdown > 1 ? 1000 * test::kSlowdown : 100);
  opt.sets.push_back("vision.cam_left.max_age_ms=" + max_age);
  opt.sets.push_back("vision.cam_right.max_age_ms=" + max_age);
  auto part = load_part(test::source_path("config/grasp_robot.yaml"), opt);
  Signal signal;
  // 3 s of each loop: about 90 frames per camera, 600 DSACON32 frames, 300 WSG 50 states
  auto vision = std::make_unique<CountingTap>(
      *part, std::vector<std::string>{"vision.cam_left.so.valid", "vision.cam_right.so.valid"},
      std::vector<std::string>{"vision.cam_left.so.frames", "vision.cam_right.so.frames", "vision.pair.so.pairs"}, 90, signal);
  auto hand = std::make_unique<CountingTap>(
      *part, std::vector<std::string>{"hand.tactile.so.valid", "hand.gripper.so.valid"},
      std::vector<std::string>{"hand.tactile.so.frames", "hand.gripper.so.updates"}, 600, signal);
  CountingTap* taps[2] = {vision.get(), hand.get()};
  part->add_tap("vision", std::move(vision));
  part->add_tap("hand", std::move(hand));
  part->start();
  {
    std::unique_lock<std::mutex> lk(signal.m);
    signal.cv.wait_for(lk, test::scaled(120s), [&] { return signal.done == 2; });
  }
  part->stop();  // joins the loop threads: their tap results are complete either way
  robot.kill_group(SIGINT);
  robot.wait(30s);
  const char* loop[2] = {"vision", "hand"};
  for (int k = 0; k < 2; ++k) {
    const CountingTap& t = *taps[k];
    ASSERT_TRUE(t.finished()) << "the " << loop[k] << " loop's drivers never delivered for 20 cycles in a row, or it ran only "
                              << t.counted() << " counted cycles; robot_sim said:\n" << robot.out() << robot.err();
    EXPECT_EQ(t.allocations(), 0u) << "allocations on the " << loop[k] << " loop's thread in " << t.counted() << " cycles ("
                                   << t.unhealthy() << " of them with a driver not valid)";
    for (size_t i = 0; i < t.progress_count(); ++i)  // the drivers were busy while it counted
      EXPECT_GE(t.advanced(i), k == 0 ? 20.0 : 100.0) << t.name(i) << " in the counted cycles";
  }
}
