// Writes the DSACON32 seeds of corpus/dsacon/ with the protocol's own encoder (not part of
// the build; run by hand when the protocol changes):
//   g++ -std=c++17 -I modules tests/fuzz/make_dsacon_seeds.cpp modules/tactile/dsacon_protocol.cpp -o /tmp/seeds
//   /tmp/seeds tests/fuzz/corpus/dsacon
// Each seed is one chunk-size byte (see fuzz_dsacon.cpp) followed by the byte stream.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "tactile/dsacon_protocol.h"

namespace dsa = mca::tactile::dsa;

namespace {

void write(const std::string& dir, const std::string& name, uint8_t chunk_seed, const std::vector<uint8_t>& stream) {
  std::ofstream out(dir + "/" + name, std::ios::binary);
  out.put(char(chunk_seed));
  out.write(reinterpret_cast<const char*>(stream.data()), std::streamsize(stream.size()));
}

std::vector<uint8_t> frame(uint32_t ts, bool rle, uint16_t contact) {
  uint16_t cells[112] = {};
  for (int i = 20; i < 28; ++i) cells[i] = uint16_t(contact + i);  // a contact on pad 0
  for (int i = 70; i < 75; ++i) cells[i] = 4095;                    // saturated cells on pad 1
  std::vector<uint8_t> payload, out;
  dsa::encode_frame(ts, cells, 112, rle, payload);
  dsa::encode_packet(dsa::kFrame, payload.data(), payload.size(), out);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  write(dir, "frame_raw", 1, frame(1000, false, 900));
  write(dir, "frame_rle", 2, frame(1005, true, 1200));
  std::vector<uint8_t> s;
  const uint8_t acq[3] = {dsa::kStartFlag | dsa::kRleFlag, 200, 0};
  dsa::encode_packet(dsa::kAcquisition, acq, 3, s);  // a command echo
  uint8_t ok[2] = {0, 0};
  dsa::encode_packet(dsa::kQueryController, ok, 2, s);
  dsa::encode_packet(dsa::kQuerySensor, nullptr, 0, s);  // length 0: no CRC
  for (uint32_t t = 0; t < 4; ++t) {
    auto f = frame(2000 + 5 * t, t % 2, uint16_t(300 * t));
    s.insert(s.end(), f.begin(), f.end());
  }
  write(dir, "stream", 3, s);
  // garbage, a run of AA, a bad CRC, an impossible length and a truncated packet between frames
  std::vector<uint8_t> g = {0x01, 0x02, 0xAA, 0x55, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA};
  auto f = frame(3000, true, 500);
  auto bad = f;
  bad[bad.size() - 1] ^= 0xFF;
  g.insert(g.end(), bad.begin(), bad.end());
  const uint8_t huge[6] = {0xAA, 0xAA, 0xAA, 0x00, 0xFF, 0xFF};
  g.insert(g.end(), huge, huge + 6);
  g.insert(g.end(), f.begin(), f.begin() + 20);
  g.insert(g.end(), f.begin(), f.end());
  write(dir, "resync", 200, g);
  return 0;
}
