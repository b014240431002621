// With recording on, the loops still allocate nothing per cycle: the recorder's taps copy
// into preallocated rings. The loop cycles run here directly (as the simulated clock does,
// without the recorder's consumer), so that only the loop side is counted; the recording is
// then drained and checked to hold those cycles.
#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/core.hpp>

#include "mca/config.h"
#include "mca/recorder.h"
#include "mca/registry.h"
#include "support/alloc_counter.h"
#include "support/source_path.h"

using namespace mca;
using std::chrono::milliseconds;

namespace {
std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "mca_recalloc_" + std::to_string(getpid()) + "_" + name;
}

uint64_t count_of(const std::string& file, const std::string& topic) {
  mcap::Reader r(file);
  for (const auto& kv : r.channels)
    if (kv.second.topic == topic) return r.statistics->channel_message_counts[kv.first];
  return 0;
}

class Camera : public Module {
 public:
  BlackboardWriter<cv::Mat> out{this, "img"};
  void sense() override {
    cv::Mat& m = out.begin_write();
    std::memset(m.data, int(cycle() & 0xff), m.total() * m.elemSize());
    out.commit();
  }
};
}  // namespace

TEST(RecordAllocation, GraspHandLoopWithRecordingAllocatesNothing) {
  LoadOptions o;
  o.sets = {"hand.heatmap.every_n=0", "vision.overlay.every_n=0"};
  auto part = load_part(mca::test::source_path("config/grasp_part.yaml"), o);
  part->use_sim_clock(true);
  RecordConfig rc;
  rc.file = temp_path("hand.mcap");
  rc.compression = "lz4";
  Recorder rec(*part, rc);
  part->start();
  rec.start();
  part->run_for(milliseconds(200));  // vision warm-up, first plan; the recorder writes
  Loop& hand = *part->loop("hand");
  test::start_counting_allocations();
  TimePoint t = part->sim_now();
  for (int k = 0; k < 600; ++k) hand.run_cycle(t + milliseconds(5 * k));
  EXPECT_EQ(test::stop_counting_allocations(), 0u) << "allocations in 600 hand cycles with recording on";
  part->run_for(milliseconds(5));  // the consumer drains the 600 snapshots
  part->stop();
  rec.stop();
  EXPECT_EQ(rec.dropped(), 0u);
  EXPECT_EQ(count_of(rc.file, "/hand/controller/so"), 40u + 600u + 1u);
  std::remove(rc.file.c_str());
}

TEST(RecordAllocation, ImageBoardTapAllocatesNothing) {
  Part part("img");
  part.add_loop("cam", LoopConfig{milliseconds(33)});
  part.add_group("g", "cam").add<Camera>("cam");
  BlackboardOptions bo;
  bo.values = {{"type", "image"}, {"width", "640"}, {"height", "480"}};
  part.add_blackboard(Registry::instance().find_blackboard("image")->make("img", bo));
  part.use_sim_clock(true);
  part.build();
  RecordConfig rc;
  rc.file = temp_path("img.mcap");
  Recorder rec(part, rc);
  part.start();
  rec.start();
  part.run_for(milliseconds(100));
  Loop& l = *part.loop("cam");
  test::start_counting_allocations();
  TimePoint t = part.sim_now();
  for (int k = 0; k < 30; ++k) l.run_cycle(t + milliseconds(33 * k));
  EXPECT_EQ(test::stop_counting_allocations(), 0u) << "allocations in 30 camera cycles with the image recorded";
  part.run_for(milliseconds(33));
  part.stop();
  rec.stop();
  EXPECT_EQ(rec.dropped(), 0u);
  EXPECT_EQ(count_of(rc.file, "/blackboards/img"), 4u + 30u + 1u);
  std::remove(rc.file.c_str());
}
