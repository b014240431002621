// The WSG 50 simulator at its protocol, from a bare socket: what it answers to well-formed,
// malformed and refused commands, and the automatic updates it pushes.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <vector>

#include "gripper/wsg50_protocol.h"
#include "gripper/wsg50_sim.h"

using namespace mca::gripper;
using namespace mca::gripper::wsg;

namespace {
struct Client {
  int fd = -1;
  Decoder dec;
  std::vector<uint8_t> last;  // payload of the last packet taken
  explicit Client(int port) {
    fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(uint16_t(port));
    EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    dec.deliver_unknown(true);  // the answer to an unknown command echoes its id
  }
  ~Client() { close(fd); }
  void raw(const std::vector<uint8_t>& bytes) { ASSERT_EQ(write(fd, bytes.data(), bytes.size()), ssize_t(bytes.size())); }
  void send(uint8_t id, std::vector<uint8_t> pl) {
    std::vector<uint8_t> out(kMaxPacket);
    out.resize(encode(id, pl.data(), pl.size(), out.data(), out.size()));
    raw(out);
  }
  // The status of the next packet with `id` (-1: none within 3 s).
  int status_of(uint8_t id) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (std::chrono::steady_clock::now() < end) {
      Packet p;
      while (dec.next(p))
        if (p.id == id) return last.assign(p.payload, p.payload + p.length), p.status();
      pollfd q{fd, POLLIN, 0};
      if (poll(&q, 1, 50) <= 0) continue;
      uint8_t buf[1024];
      ssize_t n = read(fd, buf, sizeof buf);
      if (n <= 0) return -1;
      dec.push(buf, size_t(n));
    }
    return -1;
  }
};
std::vector<uint8_t> f32s(float a, float b, bool flags) {
  std::vector<uint8_t> v(flags ? 9 : 8);
  put_f32(v.data() + (flags ? 1 : 0), a);
  put_f32(v.data() + (flags ? 5 : 4), b);
  return v;
}
}  // namespace

TEST(Wsg50Sim, AnswersRefusesAndPushes) {
  Wsg50SimConfig cfg;
  cfg.part_width = 40;
  Wsg50Simulator sim(cfg);
  sim.start();
  Client c(sim.port());
  c.send(kPrePosition, f32s(50, 100, true));
  EXPECT_EQ(c.status_of(kPrePosition), E_NOT_INITIALIZED) << "motions before homing are refused";
  c.send(kHoming, {0});
  EXPECT_EQ(c.status_of(kHoming), E_CMD_PENDING);
  EXPECT_EQ(c.status_of(kHoming), E_SUCCESS) << "the result when the motion ends";
  c.send(kGrasp, {1, 2, 3});
  EXPECT_EQ(c.status_of(kGrasp), E_CMD_FORMAT_ERROR);
  c.send(kPrePosition, f32s(500, 100, true));
  EXPECT_EQ(c.status_of(kPrePosition), E_RANGE_ERROR);
  c.send(0x7E, {});
  EXPECT_EQ(c.status_of(0x7E), E_CMD_UNKNOWN);
  c.send(kAckFastStop, {'n', 'o', '!'});
  EXPECT_EQ(c.status_of(kAckFastStop), E_CMD_FORMAT_ERROR) << "only \"ack\" acknowledges";
  // a bad CRC from the host: dropped and counted, the next command answered
  std::vector<uint8_t> bad(kMaxPacket);
  bad.resize(encode(kStop, nullptr, 0, bad.data(), bad.size()));
  bad.at(bad.size() - 1) ^= 1;
  c.raw(bad);
  c.send(kGetForceLimit, {});
  EXPECT_EQ(c.status_of(kGetForceLimit), E_SUCCESS);
  EXPECT_EQ(sim.snapshot().crc_errors_in, 1u);
  EXPECT_EQ(get_f32(c.last.data() + 2), 20.0f);
  // a pre-position onto the part ends blocked, at the force limit
  c.send(kSetForceLimit, {0, 0, 0x20, 0x41});  // 10 N
  EXPECT_EQ(c.status_of(kSetForceLimit), E_SUCCESS);
  c.send(kPrePosition, f32s(10, 400, true));
  EXPECT_EQ(c.status_of(kPrePosition), E_CMD_PENDING);
  EXPECT_EQ(c.status_of(kPrePosition), E_AXIS_BLOCKED);
  EXPECT_NEAR(sim.snapshot().width, 40 - 10 / cfg.part_stiffness, 1e-4);
  // automatic updates of the opening every 5 ms
  c.send(kOpeningWidth, {kAutoUpdate, 5, 0});
  int updates = 0;
  for (int i = 0; i < 5; ++i) updates += c.status_of(kOpeningWidth) == E_SUCCESS;
  EXPECT_EQ(updates, 5);
  EXPECT_NEAR(get_f32(c.last.data() + 2), 37.5f, 1e-4);
  c.send(kSystemInfo, {});
  EXPECT_EQ(c.status_of(kSystemInfo), E_SUCCESS);
  EXPECT_EQ(c.last.size(), 2u + 8u) << "type, hardware revision, firmware version, serial number";
  c.send(kGraspingStats, {0});
  EXPECT_EQ(c.status_of(kGraspingStats), E_SUCCESS);
  EXPECT_EQ(c.last.size(), 2u + 8u) << "total u32, no part u16, lost u16";
  // a fast stop refuses motions until acknowledged
  c.send(kFastStop, {});
  EXPECT_EQ(c.status_of(kFastStop), E_SUCCESS);
  c.send(kRelease, f32s(80, 100, false));
  EXPECT_EQ(c.status_of(kRelease), E_ACCESS_DENIED);
  c.send(kAckFastStop, {'a', 'c', 'k'});
  EXPECT_EQ(c.status_of(kAckFastStop), E_SUCCESS);
  c.send(kRelease, f32s(80, 100, false));
  EXPECT_EQ(c.status_of(kRelease), E_CMD_PENDING);
  sim.stop();
}
