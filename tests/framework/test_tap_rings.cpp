// The tap rings (mca/tap_rings.h) under stress: one producer (a loop stepped on a thread of its
// own) and one consumer (this thread) on the smallest rings there are, as fast as both go.
// A slot handed back to the producer before the consumer is done with it shows up as a torn
// snapshot (words of two versions) here, and as a data race under ThreadSanitizer.
#include <gtest/gtest.h>
#include <poll.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include "mca/channel.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "mca/tap_rings.h"

using namespace mca;
using std::chrono::milliseconds;

namespace {

// A board whose every word is the version number: a torn copy has two different words.
struct Words {
  uint64_t v[32];
};

const detail::BlackboardRegistrar words_reg(BlackboardType{
    "test_tap_words", "32 words, all the same (tap ring stress test)", std::type_index(typeid(Words)),
    &detail::make_plain_board<Words>, [] {
      auto c = std::make_shared<BoardCodec>();
      c->snapshot_size = [](const BlackboardBase&) { return sizeof(Words); };
      c->snapshot = &plain_board_snapshot<Words>;
      c->encode = [](const unsigned char*, size_t, const std::string&, uint64_t, std::string&) {};
      return c;
    }()});

class WordWriter : public Module {
 public:
  BlackboardWriter<Words> out{this, "words"};
  SoElement n{this, "n"};
  SoElement twice{this, "twice"};
  void sense() override {
    ++count_;
    Words& w = out.begin_write();
    for (uint64_t& x : w.v) x = count_;
    out.commit();
    n.set(double(count_));
    twice.set(2.0 * double(count_));
  }

 private:
  uint64_t count_ = 0;
};

}  // namespace

TEST(TapRingStress, OneProducerOneConsumerOnTheSmallestRingsNeverTearASnapshot) {
  Part part("stress");
  part.add_loop("fast", LoopConfig{milliseconds(1)});
  part.add_group("g", "fast").add<WordWriter>("w");
  BlackboardOptions bo;
  part.add_blackboard(Registry::instance().find_blackboard("test_tap_words")->make("words", bo));
  part.use_sim_clock(true);
  part.build();
  // a budget of one byte: every ring at its smallest (16 cycles of vectors, 2 board slots)
  TapRings rings(part, select_channels(describe_channels(part), {"/g/w/so", "/blackboards/words"}), 1);
  ASSERT_EQ(rings.channels().size(), 2u);
  const size_t vec = rings.channels()[0].kind == ChannelKind::kVector ? 0 : 1, board = 1 - vec;
  part.start();
  constexpr int kCycles = 20000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    part.run_for(milliseconds(kCycles));  // kCycles cycles of the 1 ms loop, as fast as they go
    done.store(true);
  });
  uint64_t got[2] = {0, 0}, last[2] = {0, 0}, torn = 0, disordered = 0;
  auto take = [&](const RawTapMessage& m) {
    uint64_t version = 0;
    if (m.channel == board) {
      Words w;
      ASSERT_EQ(m.size, sizeof w);
      std::memcpy(&w, m.bytes, sizeof w);
      version = w.v[0];
      for (uint64_t x : w.v) torn += x != version;
    } else {
      version = uint64_t(m.values[0]);
      torn += m.values[1] != 2.0 * m.values[0];
    }
    disordered += version <= last[m.channel];
    last[m.channel] = version;
    ++got[m.channel];
  };
  for (bool finished = false; !finished;) {
    finished = done.load();  // a last drain after the producer's last push
    rings.drain(take);
  }
  producer.join();
  part.stop();
  EXPECT_EQ(torn, 0u) << "words of two versions in one message";
  EXPECT_EQ(disordered, 0u) << "a message not newer than the one before it";
  EXPECT_GT(got[vec], 0u);
  EXPECT_GT(got[board], 0u);
  // every cycle is either delivered or counted as dropped
  EXPECT_EQ(got[vec] + rings.dropped(vec), uint64_t(kCycles));
  EXPECT_EQ(got[board] + rings.dropped(board), uint64_t(kCycles));
}

// The same on the real clock, the way the live server consumes: the loop's own thread pushes
// and wakes the consumer through a TapWake; this thread sleeps on it, drains, and says from
// when on it wants pushes (set_interest), as the server does.
TEST(TapRingStress, ALoopThreadAndAWokenConsumerNeverTearASnapshot) {
  Part part("stress_rt");
  part.add_loop("fast", LoopConfig{milliseconds(1)});
  part.add_group("g", "fast").add<WordWriter>("w");
  BlackboardOptions bo;
  part.add_blackboard(Registry::instance().find_blackboard("test_tap_words")->make("words", bo));
  part.build();
  TapRings rings(part, select_channels(describe_channels(part), {"/g/w/so", "/blackboards/words"}), 1);
  const size_t board = rings.channels()[0].kind == ChannelKind::kVector ? 1 : 0;
  TapWake wake;
  rings.set_wake(&wake);
  for (size_t t = 0; t < rings.tap_count(); ++t) rings.set_interest(t, 1);  // from the start
  part.start();
  uint64_t got = 0, last = 0, torn = 0, disordered = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < end) {
    wake.sleep();
    bool due = false;
    for (size_t t = 0; t < rings.tap_count(); ++t) due = due || rings.pending(t);
    if (!due) {
      pollfd pf{wake.fd(), POLLIN, 0};
      poll(&pf, 1, 50);
      wake.consume();
    }
    wake.awake();
    rings.drain([&](const RawTapMessage& m) {
      if (m.channel != board) return;
      Words w;
      std::memcpy(&w, m.bytes, sizeof w);
      for (uint64_t x : w.v) torn += x != w.v[0];
      disordered += w.v[0] <= last;
      last = w.v[0];
      ++got;
    });
    for (size_t t = 0; t < rings.tap_count(); ++t)
      rings.set_interest(t, std::chrono::steady_clock::now().time_since_epoch().count() + 500000);
  }
  part.stop();
  EXPECT_EQ(torn, 0u) << "words of two versions in one message";
  EXPECT_EQ(disordered, 0u);
  EXPECT_GT(got, 10u);
}
