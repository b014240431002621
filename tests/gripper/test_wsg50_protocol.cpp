// The WSG 50 codec: the CRC against the public drivers' vector, packets pinned byte for byte,
// every kind of malformed input (short, bad CRC, impossible length, unknown id, garbage) and
// a decoder that resynchronises after each.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "gripper/wsg50_protocol.h"

using namespace mca::gripper::wsg;

namespace {
std::vector<uint8_t> packet(uint8_t id, std::vector<uint8_t> payload) {
  std::vector<uint8_t> out(kMaxPacket);
  out.resize(encode(id, payload.data(), payload.size(), out.data(), out.size()));
  return out;
}
}  // namespace

TEST(Wsg50Crc, PreambleVectorOfThePublicDrivers) {
  const uint8_t pre[3] = {0xAA, 0xAA, 0xAA};
  // the public driver starts its receive check with 0x50F5: the CRC over the preamble
  EXPECT_EQ(crc16(pre, 3), 0x50F5);
  EXPECT_EQ(crc16(nullptr, 0), 0xFFFF) << "initial value";
  const uint8_t one = 0x01;
  EXPECT_EQ(crc16(&one, 1, 0x0000), 0x1021) << "table entry 1 is the polynomial: x^16 + x^12 + x^5 + 1";
}

TEST(Wsg50Codec, PacketsPinnedByteForByte) {
  const auto home = packet(kHoming, {0x00});
  ASSERT_EQ(home.size(), 9u);
  EXPECT_EQ(std::vector<uint8_t>(home.begin(), home.begin() + 7), (std::vector<uint8_t>{0xAA, 0xAA, 0xAA, 0x20, 0x01, 0x00, 0x00}));
  const uint16_t crc = crc16(home.data(), 7);
  EXPECT_EQ(home[7], crc & 0xFF) << "CRC low byte first, over the preamble too";
  EXPECT_EQ(home[8], crc >> 8);
  EXPECT_EQ(crc16(home.data(), home.size()), 0) << "the CRC over a packet and its CRC is 0";
  const auto stop = packet(kStop, {});
  EXPECT_EQ(stop.size(), 8u) << "an empty payload still has its CRC";
  const auto ack = packet(kAckFastStop, {'a', 'c', 'k'});
  EXPECT_EQ(std::vector<uint8_t>(ack.begin() + 3, ack.begin() + 9), (std::vector<uint8_t>{0x24, 0x03, 0x00, 0x61, 0x63, 0x6B}));
  uint8_t pl[9] = {0};
  put_f32(pl + 1, 42.5f);
  put_f32(pl + 5, 100.0f);
  const auto move = packet(kPrePosition, std::vector<uint8_t>(pl, pl + 9));
  EXPECT_EQ(move[4], 9);
  EXPECT_EQ(std::vector<uint8_t>(move.begin() + 7, move.begin() + 11), (std::vector<uint8_t>{0x00, 0x00, 0x2A, 0x42})) << "42.5f LE";
  uint8_t small[8];
  EXPECT_EQ(encode(kStop, nullptr, 0, small, 7), 0u) << "does not fit";
  std::vector<uint8_t> big(kMaxPayload + 1);
  std::vector<uint8_t> out(kMaxPacket + 8);
  EXPECT_EQ(encode(kSystemInfo, big.data(), big.size(), out.data(), out.size()), 0u) << "longer than kMaxPayload";
}

TEST(Wsg50Codec, ParsesAReplyWithItsStatus) {
  uint8_t pl[6];
  put_u16(pl, E_SUCCESS);
  put_f32(pl + 2, 12.25f);
  const auto p = packet(kOpeningWidth, std::vector<uint8_t>(pl, pl + 6));
  Packet out;
  size_t used = 0;
  ASSERT_EQ(parse(p.data(), p.size(), out, used), Parse::kPacket);
  EXPECT_EQ(used, p.size());
  EXPECT_EQ(out.id, kOpeningWidth);
  EXPECT_EQ(out.length, 6);
  EXPECT_EQ(out.status(), E_SUCCESS);
  EXPECT_EQ(get_f32(out.payload + 2), 12.25f);
}

TEST(Wsg50Codec, EveryMalformedInputIsNamed) {
  const auto good = packet(kForce, {0x00, 0x00, 0x00, 0x00, 0x80, 0x3F});
  Packet out;
  size_t used = 99;
  for (size_t n = 0; n < good.size(); ++n) {
    EXPECT_EQ(parse(good.data(), n, out, used), Parse::kNeedMore) << "a true prefix of " << n << " bytes";
    EXPECT_EQ(used, 0u);
  }
  auto bad = good;
  bad[8] ^= 0x01;
  EXPECT_EQ(parse(bad.data(), bad.size(), out, used), Parse::kBadCrc) << "a flipped payload bit";
  bad = good;
  bad.at(bad.size() - 1) ^= 0x80;
  EXPECT_EQ(parse(bad.data(), bad.size(), out, used), Parse::kBadCrc) << "a flipped CRC bit";
  bad = good;
  put_u16(bad.data() + 4, uint16_t(kMaxPayload + 1));
  EXPECT_EQ(parse(bad.data(), bad.size(), out, used), Parse::kOversize);
  const auto unknown = packet(0x7E, {0x01});
  EXPECT_EQ(parse(unknown.data(), unknown.size(), out, used), Parse::kUnknownId);
  EXPECT_EQ(used, unknown.size()) << "well-formed: skipped as a whole";
  const uint8_t junk[4] = {0xAA, 0x55, 0xAA, 0xAA};
  EXPECT_EQ(parse(junk, 4, out, used), Parse::kNoPreamble);
  Packet none;
  EXPECT_FALSE(none.has_status());
  EXPECT_EQ(none.status(), E_CMD_FORMAT_ERROR) << "a reply too short for a status is malformed";
}

TEST(Wsg50Codec, StatusAndCommandNames) {
  EXPECT_STREQ(status_name(E_SUCCESS), "E_SUCCESS");
  EXPECT_STREQ(status_name(26), "E_CMD_PENDING");
  EXPECT_STREQ(status_name(18), "E_CMD_FAILED");
  EXPECT_STREQ(status_name(30), "E_FILE_EXISTS");
  EXPECT_STREQ(status_name(31), "E_UNKNOWN");
  EXPECT_STREQ(command_name(kGrasp), "grasp");
  EXPECT_TRUE(known_command(kSystemInfo));
  EXPECT_FALSE(known_command(0x7E));
  EXPECT_STREQ(grasp_state_name(kHolding), "holding");
}

TEST(Wsg50Decoder, ResynchronisesAfterEveryKindOfDamage) {
  const auto good = packet(kGraspingState, {0x00, 0x00, 0x04});
  std::vector<uint8_t> s = {0x13, 0xAA, 0x37};  // garbage
  s.insert(s.end(), good.begin(), good.end());
  auto bad_crc = good;
  bad_crc.at(bad_crc.size() - 1) ^= 1;
  s.insert(s.end(), bad_crc.begin(), bad_crc.end());
  s.insert(s.end(), {0xAA, 0xAA, 0xAA, 0x41, 0xFF, 0xFF});  // impossible length
  const auto unknown = packet(0x7E, {1, 2});
  s.insert(s.end(), unknown.begin(), unknown.end());
  s.insert(s.end(), good.begin(), good.end());
  s.insert(s.end(), good.begin(), good.begin() + 5);  // truncated: swallows part of the next
  s.insert(s.end(), good.begin(), good.end());
  s.insert(s.end(), good.begin(), good.end());
  Decoder d;
  int packets = 0;
  for (uint8_t b : s) {  // byte by byte: the hardest case for a streaming decoder
    d.push(&b, 1);
    Packet p;
    while (d.next(p)) {
      EXPECT_EQ(p.id, kGraspingState);
      ASSERT_EQ(p.length, 3);
      EXPECT_EQ(p.payload[2], 4);
      ++packets;
    }
  }
  EXPECT_GE(packets, 3);
  EXPECT_LE(packets, 4);
  EXPECT_GE(d.stats().crc_errors, 1u);
  EXPECT_GE(d.stats().oversize, 1u);
  EXPECT_EQ(d.stats().unknown_ids, 1u);
  EXPECT_GE(d.stats().skipped_bytes, 3u);
}

TEST(Wsg50Decoder, AllAtOnceEqualsByteByByte) {
  std::vector<uint8_t> s;
  for (int i = 0; i < 50; ++i) {
    const auto p = packet(kOpeningWidth, {0, 0, uint8_t(i), 0, 0, 0});
    s.insert(s.end(), p.begin(), p.end());
  }
  Decoder d;
  d.push(s.data(), s.size());
  Packet p;
  int n = 0;
  while (d.next(p)) EXPECT_EQ(p.payload[2], n++);
  EXPECT_EQ(n, 50);
  EXPECT_EQ(d.buffered(), 0u);
}

TEST(Wsg50Decoder, RandomBytesNeverCrashOrWedgeIt) {
  std::mt19937 rng(11);
  Decoder d;
  const auto good = packet(kSpeed, {0, 0, 1, 2, 3, 4});
  int found = 0;
  for (int round = 0; round < 300; ++round) {
    std::vector<uint8_t> junk(1 + rng() % 900);
    for (auto& b : junk) b = (rng() % 4 == 0) ? 0xAA : uint8_t(rng());
    d.push(junk.data(), junk.size());
    d.push(good.data(), good.size());
    Packet p;
    while (d.next(p)) found += p.id == kSpeed && p.length == 6 && p.payload[5] == 4;
    EXPECT_LE(d.buffered(), 4 * kMaxPacket);
  }
  EXPECT_GT(found, 200) << "a junk length may swallow a good packet now and then; most arrive";
}
