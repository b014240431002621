// The core side of remote edges (mca/remote.h), without any middleware: the `remote:` block's
// diagnostics (file:line:column like the rest of the loader), and the subscription module's
// semantics under the simulated clock - values reach the target in the cycle they are taken,
// age and alive are right in that same cycle, a stale sample is not alive.
#include <gtest/gtest.h>

#include "support/status_assert.h"

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "mca/config.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "mca/remote.h"

namespace fs = std::filesystem;
using namespace mca;
using namespace std::chrono_literals;

namespace {

struct TempDir {
  fs::path dir;
  TempDir() {
    static int counter = 0;
    dir = fs::temp_directory_path() / ("mca_remote_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    fs::path p = dir / name;
    std::ofstream(p) << text;
    return p.string();
  }
};

const std::string kHead = R"(part: r
loops:
  fast: {period: 5ms}
groups:
  hand:
    loop: fast
    modules:
      features: {type: tactile.Features}
      pid: {type: control.Pid}
)";

// The error of loading kHead + `remote` ("" if it loads), the temp folder cut off.
std::string load_error(const std::string& remote) {
  TempDir t;
  std::string f = t.write("part.yaml", kHead + remote);
  try {
    load_part(f);
    return "";
  } catch (const ConfigError& e) {
    std::string m = e.what();
    size_t cut = m.find(t.dir.string());
    if (cut != std::string::npos) m.replace(cut, t.dir.string().size() + 1, "");
    return m;
  }
}

TEST(RemoteConfig, AGoodBlockLoads) {
  EXPECT_EQ(load_error(R"(remote:
  domain: 3
  publish:
    - {topic: hand/cells, from: "hand.features.si[0:8]", rate: 100Hz, qos: {reliability: best_effort, history: 1, deadline: 200ms}}
  subscribe:
    - {topic: grasp/plan, to: "hand.features.si[8:16]", max_age: 200ms, qos: {liveliness: 1s, durability: transient_local}}
)"),
            "");
}

// Without a topic, a publication takes its channel's name (mca/channel.h, as in MCAP files).
TEST(RemoteConfig, DefaultTopicIsTheChannelName) {
  TempDir t;
  std::string f = t.write("part.yaml", kHead + R"(remote:
  publish:
    - {from: "hand.features.so[force, contact]"}
)");
  auto part = load_part(f);
  ASSERT_EQ(remote_config(*part).publish.size(), 1u);
  EXPECT_EQ(remote_config(*part).publish[0].topic, "hand/features/so");
}

TEST(RemoteConfig, UnknownTypeNamesFileLineAndKnownTypes) {
  std::string e = load_error(R"(remote:
  publish:
    - {topic: a, from: hand.features.so, type: std_msgs/msg/Float32MultiArray}
)");
  EXPECT_NE(e.find("part.yaml:12:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown topic type 'std_msgs/msg/Float32MultiArray'"), std::string::npos) << e;
  EXPECT_NE(e.find("std_msgs/msg/Float64MultiArray, sensor_msgs/msg/JointState, sensor_msgs/msg/Image"), std::string::npos) << e;
}

TEST(RemoteConfig, SizeMismatchBetweenPublishedVectorAndSubscriptionTarget) {
  std::string e = load_error(R"(remote:
  publish:
    - {topic: cells, from: "hand.features.si[0:8]"}
  subscribe:
    - {topic: cells, to: "hand.features.si[8:17]"}
)");
  EXPECT_NE(e.find("part.yaml:14:"), std::string::npos) << e;
  EXPECT_NE(e.find("rt/cells carries 9 values here but 8 at"), std::string::npos) << e;
}

TEST(RemoteConfig, OneTopicOneType) {
  std::string e = load_error(R"(remote:
  publish:
    - {topic: js, from: hand.features.so, type: sensor_msgs/msg/JointState}
  subscribe:
    - {topic: js, to: "hand.features.si[0:2]"}
)");
  EXPECT_NE(e.find("part.yaml:14:"), std::string::npos) << e;
  EXPECT_NE(e.find("one topic has one type"), std::string::npos) << e;
}

// A vector receives Float64MultiArray or JointState (its positions); an Image is refused at its type.
TEST(RemoteConfig, AnImageIsNotReceivedIntoAVector) {
  std::string e = load_error(R"(remote:
  subscribe:
    - {topic: js, to: "hand.features.si[0:2]", type: sensor_msgs/msg/JointState}
    - {topic: img, to: "hand.features.si[2:4]",
       type: sensor_msgs/msg/Image}
)");
  EXPECT_NE(e.find("part.yaml:14:"), std::string::npos) << e;  // at its type
  EXPECT_NE(e.find("subscription rt/img: a vector receives std_msgs/msg/Float64MultiArray or sensor_msgs/msg/JointState"),
            std::string::npos) << e;
  EXPECT_NE(e.find("'to_blackboard: BOARD' instead of 'to'"), std::string::npos) << e;
}

// ---- images into a blackboard (to_blackboard) -----------------------------------------------

// kHead's lines 1-9, then these boards on 10-12; a remote block after them starts on line 13,
// its first entry on line 15.
const std::string kBoards = R"(blackboards:
  cam: {type: image, width: 8, height: 4, format: rgb8}
  nums: {type: doubles, size: 3}
)";

TEST(RemoteConfig, AnImageSubscriptionWritesItsBoard) {
  TempDir t;
  std::string f = t.write("part.yaml", kHead + kBoards + R"(remote:
  subscribe:
    - {topic: camera/left, to_blackboard: cam, type: sensor_msgs/msg/Image, max_age: 200ms}
)");
  auto part = load_part(f);
  auto& in = dynamic_cast<RemoteBoardInput&>(part->get("hand.left"));  // the only group; named like the topic's last word
  EXPECT_EQ(in.board, "cam");
  EXPECT_EQ(in.max_age, 200ms);
  EXPECT_EQ(part->blackboard("cam")->writer, "hand.left");
  EXPECT_EQ(in.rows(), 4);
  EXPECT_EQ(in.cols(), 8);
  EXPECT_TRUE(in.rgb());
  EXPECT_EQ(in.pixel_bytes(), 8u * 4u * 3u);
  ASSERT_EQ(in.so().size(), 7u);
  EXPECT_EQ(in.so().element(5).name, "left_incompatible");
  EXPECT_EQ(in.so().element(6).name, "left_stale");
  EXPECT_EQ(in.so().element(0).name, "left_age_s");
  EXPECT_EQ(in.so().element(0).unit, "s");
  EXPECT_EQ(in.so().element(1).name, "left_alive");
  EXPECT_EQ(in.so().element(2).name, "left_received");
  EXPECT_EQ(in.so().element(3).name, "left_rejected");
  EXPECT_EQ(in.so().element(4).name, "left_foreign");
}

// The subscription takes its board's codec from the registry it is given (the part's,
// LoadOptions::registry), not from the process-wide one.
TEST(RemoteConfig, AnImageSubscriptionFindsItsBoardTypeInThePartsRegistry) {
  auto build = [](const Registry& registry) {
    Part part("r");
    part.add_loop("fast", LoopConfig{5ms});
    BlackboardOptions bo;
    bo.values = {{"type", "image"}, {"width", "8"}, {"height", "4"}, {"format", "rgb8"}};
    part.add_blackboard(Registry::instance().find_blackboard("image")->make("cam", bo));
    auto in = std::make_unique<RemoteBoardInput>(std::type_index(typeid(cv::Mat)), registry);
    RemoteBoardInput& held = *in;
    in->board = "cam";
    in->topic = "camera/left";
    part.add_group("hand", "fast").add("left", std::move(in), "remote.ImageSubscription");
    part.bind_blackboard("hand.left", "image", "cam");
    part.build();
    return held.pixel_bytes();
  };
  EXPECT_EQ(build(Registry::instance()), 8u * 4u * 3u);
  Registry empty;  // knows no image boards
  try {
    build(empty);
    ADD_FAILURE() << "the subscription found the image codec in the process-wide registry";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be written from received messages"), std::string::npos) << e.what();
  }
}

TEST(RemoteConfig, ImageSubscriptionErrors) {
  auto err = [](const std::string& entry) { return load_error(kBoards + "remote:\n  subscribe:\n" + entry); };
  // an unknown board: at to_blackboard, with the known ones
  std::string e = err("    - {topic: a, to_blackboard: nope, type: sensor_msgs/msg/Image}\n");
  EXPECT_NE(e.find("part.yaml:15:33:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown blackboard 'nope' for the subscription rt/a; known: cam, nums"), std::string::npos) << e;
  // a board of another type
  e = err("    - {topic: a, to_blackboard: nums, type: sensor_msgs/msg/Image}\n");
  EXPECT_NE(e.find("part.yaml:15:33:"), std::string::npos) << e;
  EXPECT_NE(e.find("subscription rt/a: blackboard 'nums' is of type 'doubles'; images are received into image boards only"),
            std::string::npos) << e;
  // another type than Image into a board: at the type, or at the entry for the default
  e = err("    - {topic: a, to_blackboard: cam,\n       type: sensor_msgs/msg/JointState}\n");
  EXPECT_NE(e.find("part.yaml:16:"), std::string::npos) << e;
  EXPECT_NE(e.find("subscription rt/a: a blackboard receives sensor_msgs/msg/Image, not sensor_msgs/msg/JointState"),
            std::string::npos) << e;
  e = err("    - {topic: a, to_blackboard: cam}\n");
  EXPECT_NE(e.find("part.yaml:15:"), std::string::npos) << e;
  EXPECT_NE(e.find("not std_msgs/msg/Float64MultiArray (the default); give 'type: sensor_msgs/msg/Image'"), std::string::npos) << e;
  // an Image without to_blackboard: at the type
  e = err("    - {topic: a, group: hand, size: 3,\n       type: sensor_msgs/msg/Image}\n");
  EXPECT_NE(e.find("part.yaml:16:"), std::string::npos) << e;
  EXPECT_NE(e.find("an image goes into an image blackboard ('to_blackboard: BOARD' instead of 'to')"), std::string::npos) << e;
  // both to and to_blackboard
  e = err("    - {topic: a, to: hand.pid.si, to_blackboard: cam, type: sensor_msgs/msg/Image}\n");
  EXPECT_NE(e.find("part.yaml:15:"), std::string::npos) << e;
  EXPECT_NE(e.find("rt/a has both 'to' (a vector input) and 'to_blackboard' (an image board); give one of them"),
            std::string::npos) << e;
  // a size with a board
  e = err("    - {topic: a, to_blackboard: cam, type: sensor_msgs/msg/Image, size: 3}\n");
  EXPECT_NE(e.find("part.yaml:15:"), std::string::npos) << e;
  EXPECT_NE(e.find("'size' is for a subscription without a target"), std::string::npos) << e;
  // a second writer of the board: another subscription, told at its to_blackboard
  e = err("    - {topic: a, to_blackboard: cam, type: sensor_msgs/msg/Image}\n"
          "    - {topic: b, to_blackboard: cam, type: sensor_msgs/msg/Image}\n");
  EXPECT_NE(e.find("part.yaml:16:33:"), std::string::npos) << e;
  EXPECT_NE(e.find("subscription rt/b: blackboard 'cam' already has a writer, module 'hand.a' (remote.ImageSubscription)"),
            std::string::npos) << e;
  EXPECT_NE(e.find("a blackboard has one writer"), std::string::npos) << e;
  // one topic, two types: a vector published, an image subscribed
  e = err("    - {topic: a, to_blackboard: cam, type: sensor_msgs/msg/Image}\n"
          "  publish:\n    - {topic: a, from: hand.features.so}\n");
  EXPECT_NE(e.find("part.yaml:15:"), std::string::npos) << e;
  EXPECT_NE(e.find("topic rt/a is sensor_msgs/msg/Image here but std_msgs/msg/Float64MultiArray at"), std::string::npos) << e;
  EXPECT_NE(e.find("one topic has one type"), std::string::npos) << e;
  // a group that does not exist
  e = err("    - {topic: a, to_blackboard: cam, type: sensor_msgs/msg/Image, group: arm}\n");
  EXPECT_NE(e.find("part.yaml:15:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown group 'arm' for the subscription rt/a; known: hand"), std::string::npos) << e;
}

// The board's other writer is a module: the subscription is told, at its to_blackboard,
// whichever of the two the part binds first; with two groups the entry names its group.
TEST(RemoteConfig, ImageSubscriptionIntoABoardAModuleWritesAndItsGroup) {
  TempDir t;
  auto error = [&](const std::string& text) {
    std::string f = t.write("part.yaml", text);
    try {
      load_part(f);
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  const std::string head = R"(part: r
loops:
  fast: {period: 5ms}
blackboards:
  cam: {type: image, width: 8, height: 4, format: gray8}
groups:
  eye:
    loop: fast
    modules:
      src: {type: vision.ImageSource, blackboards: {image: cam}}
  hand:
    loop: fast
    modules:
      pid: {type: control.Pid}
remote:
  subscribe:
)";
  std::string e = error(head + "    - {topic: cam, to_blackboard: cam, type: sensor_msgs/msg/Image, group: hand}\n");
  EXPECT_NE(e.find("part.yaml:17:35:"), std::string::npos) << e;
  EXPECT_NE(e.find("subscription rt/cam: blackboard 'cam' already has a writer, module 'eye.src' (vision.ImageSource) (port 'image')"),
            std::string::npos) << e;
  e = error(head + "    - {topic: cam, to_blackboard: cam, type: sensor_msgs/msg/Image}\n");
  EXPECT_NE(e.find("part.yaml:17:"), std::string::npos) << e;
  EXPECT_NE(e.find("subscription rt/cam needs a 'group' to join: the group whose loop takes the images into blackboard 'cam'"),
            std::string::npos) << e;
  EXPECT_NE(e.find("groups: eye, hand"), std::string::npos) << e;
}

// The image subscription module under the simulated clock, its mailbox written as the
// middleware would: the image is in the board in the cycle it is taken, stamped with that
// cycle, with age and alive as a vector subscription's.
TEST(RemoteBoardInput, TheImageIsInTheBoardInTheCycleItIsTaken) {
  TempDir t;
  std::string f = t.write("part.yaml", kHead + kBoards + R"(remote:
  subscribe:
    - {topic: camera/left, to_blackboard: cam, type: sensor_msgs/msg/Image, max_age: 50ms}
)");
  auto part = load_part(f);
  part->use_sim_clock(true);
  auto& in = dynamic_cast<RemoteBoardInput&>(part->get("hand.left"));
  const BlackboardBase* board = part->blackboard("cam");
  const double* age = part->element("hand.left.so.left_age_s");
  const double* alive = part->element("hand.left.so.left_alive");
  const double* received = part->element("hand.left.so.left_received");
  const double* rejected = part->element("hand.left.so.left_rejected");
  part->start();
  part->run_cycles(2);
  EXPECT_EQ(*age, -1.0);
  EXPECT_EQ(*alive, 0.0);
  EXPECT_EQ(board->sequence(), 0u);
  for (size_t k = 0; k < in.pixel_bytes(); ++k) in.pixels()[k] = static_cast<unsigned char>(k);
  in.set_arrival(0);
  in.publish();
  in.received.fetch_add(1);  // as the middleware counts each sample that arrives
  in.rejected.store(2);  // as the middleware counts them
  part->run_cycles(1);
  EXPECT_EQ(board->sequence(), 1u);
  EXPECT_EQ(*age, 0.0);
  EXPECT_EQ(*alive, 1.0);
  EXPECT_EQ(*received, 1.0);
  EXPECT_EQ(*rejected, 2.0);
  {
    auto r = static_cast<const Blackboard<cv::Mat>*>(board)->read();
    ASSERT_TRUE(r);
    ASSERT_EQ(r->rows, 4);
    ASSERT_EQ(r->cols, 8);
    ASSERT_EQ(r->type(), CV_8UC3);
    EXPECT_EQ(r->at<cv::Vec3b>(0, 0), cv::Vec3b(0, 1, 2));
    EXPECT_EQ(r->at<cv::Vec3b>(3, 7), cv::Vec3b(93, 94, 95));  // the last pixel: bytes 93..95
  }
  part->run_cycles(11);  // 55 ms later: stale
  EXPECT_NEAR(*age, 0.055, 1e-9);
  EXPECT_EQ(*alive, 0.0);
  EXPECT_EQ(board->sequence(), 1u);  // nothing new: no new version
  part->stop();
}

TEST(RemoteConfig, EndpointsAndNames) {
  std::string e = load_error("remote:\n  subscribe:\n    - {topic: a, to: hand.pid.so}\n");
  EXPECT_NE(e.find("is an output; a subscription writes an input"), std::string::npos) << e;
  e = load_error("remote:\n  subscribe:\n    - {topic: a, to: hand.nobody.si}\n");
  EXPECT_NE(e.find("part.yaml:12:"), std::string::npos) << e;
  EXPECT_NE(e.find("nobody"), std::string::npos) << e;
  e = load_error("remote:\n  publish:\n    - {topic: a, from: \"hand.pid.so[nope]\"}\n");
  EXPECT_NE(e.find("part.yaml:12:"), std::string::npos) << e;
  EXPECT_NE(e.find("nope"), std::string::npos) << e;
  e = load_error("remote:\n  publish:\n    - {topic: /bad//name, from: hand.features.so}\n");
  EXPECT_NE(e.find("is not a ROS topic name"), std::string::npos) << e;
  e = load_error("remote:\n  subscribe:\n    - {topic: a/pid, to: hand.features.si}\n");
  EXPECT_NE(e.find("already has a child 'pid'"), std::string::npos) << e;
  e = load_error("remote:\n  publish:\n    - {topic: a, from: hand.features.so}\n    - {topic: a, from: hand.features.si}\n");
  EXPECT_NE(e.find("part.yaml:13:"), std::string::npos) << e;
  EXPECT_NE(e.find("rt/a is published twice"), std::string::npos) << e;
}

// Subscription semantics, simulated clock, the mailbox written as the middleware would.
TEST(RemoteInput, ValuesAgeAndAliveInTheCycleTheSampleIsTaken) {
  TempDir t;
  std::string f = t.write("part.yaml", kHead + R"(remote:
  subscribe:
    - {topic: grasp/plan, to: "hand.features.si[0:3]", max_age: 50ms}
)");
  auto part = load_part(f);
  part->use_sim_clock(true);
  auto& in = dynamic_cast<RemoteInput&>(part->get("hand.plan"));
  ASSERT_EQ(in.size(), 3u);
  // 3 values, plan_age_s, plan_alive, plan_received, plan_rejected, plan_foreign, plan_incompatible, plan_stale
  EXPECT_EQ(in.so().size(), 10u);
  const double* age = part->element("hand.plan.so.plan_age_s");
  const double* alive = part->element("hand.plan.so.plan_alive");
  const DataVector& target = part->get("hand.features").si();
  part->start();
  part->run_cycles(2);
  EXPECT_EQ(*age, -1.0);
  EXPECT_EQ(*alive, 0.0);
  double* w = in.mailbox().write_buffer();
  w[0] = 10, w[1] = 20, w[2] = 30, w[3] = 0;
  in.mailbox().publish();
  in.received.fetch_add(1);  // as the middleware counts each sample that arrives
  part->run_cycles(1);
  EXPECT_EQ(target[0], 10.0);  // through the edge into the target, same cycle
  EXPECT_EQ(target[2], 30.0);
  EXPECT_EQ(*age, 0.0);
  EXPECT_EQ(*alive, 1.0);
  part->run_cycles(10);  // 50 ms later: still just within max_age
  EXPECT_NEAR(*age, 0.050, 1e-9);
  EXPECT_EQ(*alive, 1.0);
  part->run_cycles(1);  // 55 ms: stale, seen in that cycle
  EXPECT_NEAR(*age, 0.055, 1e-9);
  EXPECT_EQ(*alive, 0.0);
  EXPECT_EQ(target[0], 10.0);  // the values stay (the status says they are stale)
  w = in.mailbox().write_buffer();
  w[0] = 11, w[1] = 21, w[2] = 31, w[3] = 0;
  in.mailbox().publish();
  in.received.fetch_add(1);  // as the middleware counts each sample that arrives
  in.writer_alive.store(false);  // liveliness lost: not alive however young the sample
  part->run_cycles(1);
  EXPECT_EQ(target[0], 11.0);
  EXPECT_EQ(*alive, 0.0);
  in.writer_alive.store(true);
  part->run_cycles(1);
  EXPECT_EQ(*alive, 1.0);
  EXPECT_EQ(*part->element("hand.plan.so.plan_received"), 2.0);
  part->stop();
}

// Into a controller input: the PID's setpoint from a remote publisher, its output in the same cycle.
TEST(RemoteInput, IntoAControllerInputSameCycle) {
  TempDir t;
  std::string f = t.write("part.yaml", kHead + R"(remote:
  subscribe:
    - {topic: setpoint, to: "hand.pid.ci[setpoint]"}
)");
  auto part = load_part(f);
  part->use_sim_clock(true);
  auto& in = dynamic_cast<RemoteInput&>(part->get("hand.setpoint"));
  ASSERT_EQ(in.size(), 1u);
  EXPECT_EQ(in.element_names()[0], "setpoint");
  part->start();
  part->run_cycles(1);
  double* w = in.mailbox().write_buffer();
  w[0] = 2.5, w[1] = 0;
  in.mailbox().publish();
  in.received.fetch_add(1);  // as the middleware counts each sample that arrives
  part->run_cycles(1);
  EXPECT_EQ(part->get("hand.pid").ci()[0], 2.5);
  EXPECT_EQ(*part->element("hand.pid.co.output"), 2.5);  // kp 1, measured 0: in the cycle it arrived
  EXPECT_EQ(*part->element("hand.setpoint.so.setpoint_alive"), 1.0);  // no max_age: alive while the publisher lives
  part->stop();
}

TEST(RemoteInput, WithoutTargetTheModuleHoldsTheValues) {
  TempDir t;
  std::string f = t.write("part.yaml", kHead + R"(remote:
  subscribe:
    - {topic: cmd, group: hand, size: 4, qos: {deadline: 20ms}}
)");
  auto part = load_part(f);
  auto& in = dynamic_cast<RemoteInput&>(part->get("hand.cmd"));
  EXPECT_EQ(in.size(), 4u);
  EXPECT_EQ(in.max_age, 20ms);  // max_age defaults to the deadline
  EXPECT_TRUE(part->element("hand.cmd.so.v3"));
}

// grasp.Controller's plan_alive gate: a plan that is stale (plan_alive 0, a remote plan's
// <name>_alive) starts no grasp, however good it looks; a live one does.
TEST(RemoteInput, TheGraspControllerStartsNoGraspOnAStalePlan) {
  TempDir t;
  std::string f = t.write("part.yaml", R"(part: gate
loops:
  hand: {period: 5ms}
groups:
  hand:
    loop: hand
    modules:
      controller: {type: grasp.Controller}
)");
  auto part = load_part(f);
  part->use_sim_clock(true);
  const double* state = part->element("hand.controller.so.state");
  part->start();
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.controller.si.plan_ok", 2)));
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.controller.si.width", 0.05)));
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.controller.si.plan_alive", 0)));
  part->run_cycles(20);
  EXPECT_EQ(*state, 0.0) << "left wait-plan on a stale plan";
  ASSERT_TRUE(mca::test::is_ok(part->set_value("hand.controller.si.plan_alive", 1)));
  part->run_cycles(3);
  EXPECT_EQ(*state, 1.0) << "a live plan starts the approach";
  part->stop();
}

}  // namespace
