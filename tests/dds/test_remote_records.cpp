// The `remote:` block's diagnostics for mcakit's records (mcakit_msgs/msg/GraspPlan,
// StereoMatches), `frame_id` and `publish_clock`: each refused at its line with what was
// expected, without any middleware.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "mca/config.h"
#include "mca/part.h"
#include "mca/remote.h"

namespace fs = std::filesystem;
using namespace mca;

namespace {

// Lines 1-9; a remote block after them starts on line 10, its first entry on line 12.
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

std::string load_error(const std::string& remote) {
  const fs::path f = fs::temp_directory_path() / ("mca_remote_records_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(f) << kHead + remote;
  std::string m;
  try {
    load_part(f.string());
  } catch (const ConfigError& e) {
    m = e.what();
  }
  fs::remove(f);
  return m;
}

TEST(RemoteRecords, APublishedRecordIsTheFlatRecordOfItsModule) {
  const std::string e = load_error(R"(remote:
  publish:
    - {topic: grasp/plan, from: "hand.features.si[0:8]",
       type: mcakit_msgs/msg/GraspPlan}
)");
  EXPECT_NE(e.find(".yaml:13:"), std::string::npos) << e;  // at its type
  EXPECT_NE(e.find("a mcakit_msgs/msg/GraspPlan travels as the flat record of vision.PlanOut (1583 values"), std::string::npos)
      << e;
  EXPECT_NE(e.find("this vector has 8"), std::string::npos) << e;
}

TEST(RemoteRecords, ASubscribedRecordNeedsAnInputOfTheRecordsSize) {
  const std::string e = load_error(R"(remote:
  subscribe:
    - {topic: vision/matches, to: "hand.features.si[0:8]",
       type: mcakit_msgs/msg/StereoMatches}
)");
  EXPECT_NE(e.find(".yaml:13:"), std::string::npos) << e;
  EXPECT_NE(e.find("subscription rt/vision/matches into hand.features.si[0:8]: a mcakit_msgs/msg/StereoMatches travels as the "
                   "flat record of vision.MatchesOut (61 values"),
            std::string::npos)
      << e;
}

TEST(RemoteRecords, KnownTypesListTheRecords) {
  const std::string e = load_error(R"(remote:
  publish:
    - {topic: a, from: hand.features.so, type: mcakit_msgs/msg/Plan}
)");
  EXPECT_NE(e.find("mcakit_msgs/msg/GraspPlan, mcakit_msgs/msg/StereoMatches"), std::string::npos) << e;
}

TEST(RemoteRecords, AFloat64MultiArrayHasNoFrameId) {
  const std::string e = load_error(R"(remote:
  publish:
    - {topic: a, from: "hand.features.si[0:2]", type: sensor_msgs/msg/JointState, frame_id: pads}
    - {topic: b, from: "hand.features.si[0:2]", frame_id: pads}
)");
  EXPECT_NE(e.find(".yaml:13:"), std::string::npos) << e;
  EXPECT_NE(e.find("std_msgs/msg/Float64MultiArray has no header"), std::string::npos) << e;
}

TEST(RemoteRecords, PublishClockIsABoolean) {
  const std::string e = load_error(R"(remote:
  publish_clock: often
)");
  EXPECT_NE(e.find(".yaml:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("publish_clock"), std::string::npos) << e;
  EXPECT_EQ(load_error("remote:\n  publish_clock: true\n"), "");
}

}  // namespace
