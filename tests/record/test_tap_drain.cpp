// What a drain of the channel taps reports (ChannelTaps::drain, mca/channels.h): how many
// messages it handed over, and the first encoder error with its topic, while the messages
// that failed are counted as drops of their channel; the recorder says such an error once,
// however many drains meet it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "mca/channels.h"
#include "mca/recorder.h"
#include "mca/registry.h"

using namespace mca;
using std::chrono::milliseconds;

namespace {

struct Count {
  uint64_t n;
};

// A board whose codec fails on every snapshot, as a codec does on data it cannot encode.
const detail::BlackboardRegistrar unencodable_reg(BlackboardType{
    "test_unencodable", "a count whose codec always fails (encoder error tests)", std::type_index(typeid(Count)),
    &detail::make_plain_board<Count>, [] {
      auto c = std::make_shared<BoardCodec>();
      c->schema_name = "test.Count";
      c->schema_encoding = "jsonschema";
      c->schema = "{\"type\":\"object\"}";
      c->snapshot_size = [](const BlackboardBase&) { return sizeof(Count); };
      c->snapshot = &plain_board_snapshot<Count>;
      c->encode = [](const unsigned char*, size_t, const std::string&, uint64_t, std::string&) {
        throw std::runtime_error("no encoding for a count");
      };
      return c;
    }()});

// Writes the board every cycle and one vector element beside it (its channel encodes).
class CountWriter : public Module {
 public:
  BlackboardWriter<Count> out{this, "count"};
  SoElement n{this, "n"};
  void sense() override {
    out.begin_write().n = cycle();
    out.commit();
    n.set(double(cycle()));
  }
};

// One 10 ms loop with the writer, under the simulated clock.
struct CountPart {
  Part part{"enc"};
  CountPart() {
    part.add_loop("main", LoopConfig{milliseconds(10)});
    part.add_group("g", "main").add<CountWriter>("w");
    BlackboardOptions bo;
    part.add_blackboard(Registry::instance().find_blackboard("test_unencodable")->make("count", bo));
    part.use_sim_clock(true);
    part.build();
  }
};

size_t index_of(const std::vector<Channel>& channels, const std::string& topic) {
  for (size_t i = 0; i < channels.size(); ++i)
    if (channels[i].topic == topic) return i;
  ADD_FAILURE() << "no channel " << topic;
  return 0;
}

}  // namespace

TEST(ChannelTaps, ADrainSaysHowManyItHandedOverAndTheFirstEncoderErrorWithItsTopic) {
  CountPart t;
  ChannelTaps taps(t.part, select_channels(part_channels(t.part), {"/g/w/so", "/blackboards/count"}), 1 << 16);
  ASSERT_EQ(taps.channels().size(), 2u);
  const size_t vec = index_of(taps.channels(), "/g/w/so"), board = index_of(taps.channels(), "/blackboards/count");
  t.part.start();
  t.part.run_for(milliseconds(50));  // 5 cycles
  size_t handed = 0;
  TapDrain d = taps.drain([&](const TapMessage& m) {
    EXPECT_EQ(m.channel, vec) << "a message that failed to encode was handed over";
    ++handed;
  });
  EXPECT_EQ(d.messages, 5u);
  EXPECT_EQ(handed, 5u);
  ASSERT_FALSE(d.status.ok());
  EXPECT_EQ(d.status.message(), "/blackboards/count: no encoding for a count");
  EXPECT_EQ(taps.dropped(board), 5u);
  EXPECT_EQ(taps.dropped(vec), 0u);

  TapDrain empty = taps.drain([](const TapMessage&) {});  // nothing waits: nothing failed
  EXPECT_EQ(empty.messages, 0u);
  EXPECT_TRUE(empty.status.ok()) << empty.status.message();

  t.part.run_for(milliseconds(20));  // every drain reports its own first error
  TapDrain again = taps.drain([](const TapMessage&) {});
  EXPECT_EQ(again.messages, 2u);
  EXPECT_FALSE(again.status.ok());
  EXPECT_EQ(taps.dropped(board), 7u);
  t.part.stop();
}

// Under the simulated clock the recorder drains after every cycle: 30 drains meet the error.
TEST(Recorder, AnEncoderErrorIsSaidOnceAndItsMessagesCountedAsDropped) {
  CountPart t;
  RecordConfig rc;
  rc.file = ::testing::TempDir() + "mca_tap_drain_" + std::to_string(getpid()) + ".mcap";
  Recorder rec(t.part, rc);
  ::testing::internal::CaptureStderr();
  t.part.start();
  rec.start();
  t.part.run_for(milliseconds(300));
  t.part.stop();
  rec.stop();
  const std::string err = ::testing::internal::GetCapturedStderr();
  const std::string said = "mca: recording: cannot encode /blackboards/count: no encoding for a count (counted as dropped)";
  EXPECT_NE(err.find(said), std::string::npos) << err;
  EXPECT_EQ(err.find("cannot encode"), err.rfind("cannot encode")) << "said more than once: " << err;
  EXPECT_FALSE(rec.failed()) << rec.error();
  EXPECT_EQ(rec.messages(), 30u);  // the vector channel's
  EXPECT_EQ(rec.dropped(), 30u);   // the board's
  std::remove(rc.file.c_str());
}
