// The grasp system split in two processes (config/vision_part.yaml, config/hand_part.yaml)
// over DDS on loopback, watched from outside through the hand part's own topics
// (rt/grasp/controller: the controller's SO; rt/grasp/plan_status: plan_age_s, plan_alive,
// plan_received), read with this test's own std_msgs types. Every wait is for a sample or a
// line, bounded; every process is stopped by its process group.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "Float64MultiArray.h"
#include "dds/child.h"

namespace {

using namespace std::chrono_literals;
using mca::test::Child;
using Clock = std::chrono::steady_clock;

const std::string kUriPath = "file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml";
constexpr int kDomain = 64;
// grasp.Controller SO: state, grasp_error, corrections, remeasures, state_time, sensor_losses, grasp_frame,
// plan_good_s
constexpr int kHold = 5, kWaitPlan = 0;

std::vector<std::string> part(const std::string& config, std::vector<std::string> extra = {}) {
  std::vector<std::string> a{MCA_TOOL, "run", config, "--domain", std::to_string(kDomain), "--duration", "120s"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

struct Watcher {
  dds_entity_t pp, ctl, status, vis;
  size_t vision_samples = 0;  // on rt/vision/matcher (the vision part's)
  std::vector<double> last_ctl, last_status;
  Watcher() {
    setenv("CYCLONEDDS_URI", kUriPath.c_str(), 1);
    pp = dds_create_participant(kDomain, nullptr, nullptr);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
    ctl = dds_create_reader(pp, dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/grasp/controller", nullptr, nullptr), q, nullptr);
    status = dds_create_reader(pp, dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/grasp/plan_status", nullptr, nullptr), q, nullptr);
    vis = dds_create_reader(pp, dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/vision/matcher", nullptr, nullptr), q, nullptr);
    dds_delete_qos(q);
  }
  ~Watcher() { dds_delete(pp); }
  // Takes every waiting sample of both readers (blocking up to 50 ms for one).
  void pump(const std::function<void(const std::vector<double>& ctl, const std::vector<double>& st)>& each = {}) {
    dds_entity_t ws = dds_create_waitset(pp);
    dds_entity_t rc1 = dds_create_readcondition(ctl, DDS_ANY_STATE), rc2 = dds_create_readcondition(status, DDS_ANY_STATE);
    dds_entity_t rc3 = dds_create_readcondition(vis, DDS_ANY_STATE);
    dds_waitset_attach(ws, rc1, 0);
    dds_waitset_attach(ws, rc2, 0);
    dds_waitset_attach(ws, rc3, 0);
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(50));
    {
      void* s[16] = {nullptr};
      dds_sample_info_t si[16];
      int n = dds_take(vis, s, si, 16, 16);
      for (int i = 0; i < n; ++i) vision_samples += si[i].valid_data;
      if (n > 0) dds_return_loan(vis, s, n);
    }
    for (dds_entity_t r : {ctl, status}) {
      void* s[16] = {nullptr};
      dds_sample_info_t si[16];
      int n = dds_take(r, s, si, 16, 16);
      for (int i = 0; i < n; ++i) {
        if (!si[i].valid_data) continue;
        auto* m = static_cast<std_msgs_msg_dds__Float64MultiArray_*>(s[i]);
        std::vector<double> v(m->data._buffer, m->data._buffer + m->data._length);
        (r == ctl ? last_ctl : last_status) = v;
        if (each) each(last_ctl, last_status);
      }
      if (n > 0) dds_return_loan(r, s, n);
    }
    dds_delete(ws);
  }
  // Pumps until pred() or the timeout; true if pred() became true.
  bool until(const std::function<bool()>& pred, std::chrono::milliseconds timeout,
             const std::function<void(const std::vector<double>&, const std::vector<double>&)>& each = {}) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      pump(each);
      if (pred()) return true;
    }
    return false;
  }
  double state() const { return last_ctl.empty() ? -1 : last_ctl[0]; }
  double error() const { return last_ctl.size() > 1 ? last_ctl[1] : -1; }
  double alive() const { return last_status.size() > 1 ? last_status[1] : -1; }
  double received() const { return last_status.size() > 2 ? last_status[2] : -1; }
  double good_s() const { return last_ctl.size() > 7 ? last_ctl[7] : -1; }
};

// The grasp error the one-process part ends with on the simulated clock: its report's last row.
double one_process_error(std::string* report) {
  Child ref({MCA_GRASP_PART, "config/grasp_part.yaml", "--sim-clock", "--duration", "2s"});
  EXPECT_EQ(ref.wait(60000ms), 0) << ref.err();
  *report = ref.out();
  std::smatch m;
  std::regex ended("grasp controller ended in 'hold'");
  EXPECT_TRUE(std::regex_search(ref.out(), m, ended)) << ref.out();
  // rows "      time  error  cu, cv": the last one is the accepted measurement
  std::regex row(R"(\n\s+([0-9.]+)\s+([0-9.]+)\s+(-?[0-9.]+),\s+(-?[0-9.]+))");
  double err = -1;
  for (auto it = std::sregex_iterator(ref.out().begin(), ref.out().end(), row); it != std::sregex_iterator(); ++it)
    err = std::stod((*it)[2]);
  return err;
}

TEST(GraspDistributed, StalePlanNoGraspThenHoldLikeOneProcessThenVisionSurvivesTheHand) {
  std::string report;
  const double ref_error = one_process_error(&report);
  ASSERT_GE(ref_error, 0) << report;

  const std::vector<std::string> env{"CYCLONEDDS_URI=" + kUriPath};
  Watcher w;
  // The hand starts a grasp only on a plan that stayed good (accepted, alive) for 2 s
  // (controller plan_settle_s), so that the vision part can be killed while the hand holds a
  // good plan and waits.
  Child hand(part("config/hand_part.yaml", {"--set", "hand.controller.plan_settle_s=2"}), env);
  ASSERT_TRUE(hand.wait_for("mca: running", 30000ms)) << hand.err();
  ASSERT_TRUE(w.until([&] { return w.state() == kWaitPlan; }, 20000ms)) << hand.err();

  // 1. kill -9 the vision part as soon as the hand has a good plan (plan_good_s > 0): plan_alive
  //    drops within max_age (200 ms), plus a cycle and the status sample's way, and no grasp
  //    starts on the stale plan, also after the settle time has passed
  {
    Child vision(part("config/vision_part.yaml"), env);
    ASSERT_TRUE(w.until([&] { return w.alive() == 1 && w.good_s() > 0; }, 60000ms)) << vision.err() << hand.err();
    vision.kill_group(SIGKILL);
    const auto killed = Clock::now();
    EXPECT_EQ(w.state(), kWaitPlan) << "the grasp started before the kill";
    EXPECT_LT(w.good_s(), 1.5);
    bool started = false;
    auto watch = [&](const auto& c, const auto&) { started |= !c.empty() && c[0] != kWaitPlan; };
    ASSERT_TRUE(w.until([&] { return w.alive() == 0; }, 5000ms, watch));
    const double dropped_ms = std::chrono::duration<double, std::milli>(Clock::now() - killed).count();
    EXPECT_LT(dropped_ms, 450.0) << "plan_alive fell " << dropped_ms << " ms after the kill";
    std::cout << "plan_alive fell " << dropped_ms << " ms after kill -9 of the vision part with a good plan (max_age 200 ms)\n";
    // and stays so: no grasp on the stale plan for the next 3 s (beyond the 2 s settle time)
    const auto end = Clock::now() + 3000ms;
    w.until([&] { return Clock::now() >= end; }, 5000ms, watch);
    EXPECT_FALSE(started) << "the controller left wait-plan on a stale plan";
    EXPECT_EQ(w.alive(), 0);
    EXPECT_EQ(w.good_s(), 0) << "a stale plan counted as good";
  }

  // 2. restarted, the vision part's plan is good again: the grasp resumes, runs and holds,
  //    with the one-process result
  Child vision(part("config/vision_part.yaml"), env);
  ASSERT_TRUE(w.until([&] { return w.state() == kHold; }, 60000ms)) << vision.err() << hand.err();
  w.until([&] { return w.error() >= 0; }, 2000ms);
  std::cout << "hold: grasp error " << w.error() << " mm (one process, simulated clock: " << ref_error << " mm)\n";
  // The same result: hold, within the controller's tolerance_mm (1.0) like the one-process run.
  // Which vision frame the grasp starts on depends on the real clocks (the first samples before
  // the match are lost), so the error itself varies within the tolerance (0.42-0.97 mm seen).
  EXPECT_LE(w.error(), 1.0) << "distributed hold error " << w.error() << " mm, one process " << ref_error << " mm";
  EXPECT_LE(ref_error, 1.0);

  // 3. kill the hand part: the vision part notices and keeps running, without an error storm
  ASSERT_TRUE(vision.wait_for("rt/grasp/plan: 1 subscriber(s) matched", 30000ms)) << vision.err();
  hand.kill_group(SIGKILL);
  ASSERT_TRUE(vision.wait_for("rt/grasp/plan: 0 subscriber(s) matched", 30000ms)) << vision.err();
  // it runs on (its samples keep coming), with no more than its status lines, then stops cleanly
  const size_t seen = w.vision_samples;
  EXPECT_TRUE(w.until([&] { return w.vision_samples >= seen + 10; }, 10000ms)) << vision.err();
  const size_t lines_before = std::count(vision.err().begin(), vision.err().end(), '\n');
  vision.kill_group(SIGINT);
  EXPECT_EQ(vision.wait(), 0) << vision.err();
  const size_t lines_after = std::count(vision.err().begin(), vision.err().end(), '\n');
  EXPECT_LE(lines_after - lines_before, 5u) << vision.err();
  EXPECT_NE(vision.out().find("publish   rt/grasp/plan"), std::string::npos) << vision.out();
  EXPECT_NE(vision.out().find("0 failed"), std::string::npos) << vision.out();
}

}  // namespace

namespace {

// tools/run-distributed.sh: both parts, their lines prefixed; a SIGINT to the script alone
// (as `kill -INT` sends it, not a terminal's Ctrl-C to the whole group) stops both, each with
// its summary.
TEST(GraspDistributed, RunDistributedScriptStartsBothAndForwardsSigint) {
  Child script({"/bin/bash", "tools/run-distributed.sh", "--domain", "67", "--duration", "60s"},
               {"SKIP_BUILD=1", "MCA=" + std::string(MCA_TOOL), "CYCLONEDDS_URI=" + kUriPath});
  // Both parts running (a SIGINT before a part runs ends it with 130, "interrupted before
  // starting"), and the plan's subscription matched (it may match before the hand runs).
  ASSERT_TRUE(script.wait_for("[hand] mca: running", 60000ms, true, true)) << script.out();
  ASSERT_TRUE(script.wait_for("[vision] mca: running", 60000ms, true, true)) << script.out();
  ASSERT_TRUE(script.wait_for("[hand] mca: remote: rt/grasp/plan: 1 publisher(s) matched", 60000ms, true, true))
      << script.out();
  ::kill(script.pid(), SIGINT);
  EXPECT_EQ(script.wait(30000ms), 0) << script.out();
  EXPECT_NE(script.out().find("[hand] === part 'hand' summary"), std::string::npos) << script.out();
  EXPECT_NE(script.out().find("[vision] === part 'vision' summary"), std::string::npos) << script.out();
}

}  // namespace
