// Helpers of the hostile-input tests of recordings: MCAP files built byte by byte (so that
// they can be wrong in exactly one way), and `mca` run under a memory limit and a timeout.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "tools/cli_support.h"

namespace mca::test::hostile {

namespace fs = std::filesystem;
using mca::test::Result;

inline const std::string kMca = MCA_TOOL;
constexpr int kTimeoutSeconds = 60;      // a case that takes longer has hung
constexpr size_t kMemoryKiB = 3u << 20;  // 3 GiB of address space per child

// `mca ARGS` under the memory limit and the timeout (exit 137 when the timeout killed it).
inline Result run_mca(const std::string& args) {
  return run(memory_limit(kMemoryKiB) + "timeout -s KILL " + std::to_string(kTimeoutSeconds) + " " + kMca + " " + args);
}

// A fresh directory of its own under the test temp dir, removed with the object.
struct TempDir {
  fs::path dir;
  explicit TempDir(const std::string& name) {
    dir = fs::path(::testing::TempDir()) / ("mca_hostile_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  std::string operator/(const std::string& f) const { return (dir / f).string(); }
};

inline std::string read_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
inline void write_file(const std::string& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

// MCAP pieces, little-endian as the spec has them.
inline std::string le(uint64_t v, int bytes) {
  std::string s;
  for (int i = 0; i < bytes; ++i) s += char((v >> (8 * i)) & 0xFF);
  return s;
}
inline std::string str(const std::string& s) { return le(s.size(), 4) + s; }
inline std::string rec(uint8_t op, const std::string& content) { return std::string(1, char(op)) + le(content.size(), 8) + content; }
inline std::string magic() { return std::string("\x89MCAP0\r\n", 8); }
inline std::string header() { return magic() + rec(0x01, str("") + str("hostile")); }
inline std::string schema(uint16_t id, const std::string& name, const std::string& data) {
  return rec(0x03, le(id, 2) + str(name) + str("jsonschema") + str(data));
}
inline std::string channel(uint16_t id, uint16_t schema_id, const std::string& topic,
                           const std::map<std::string, std::string>& md = {}) {
  std::string m;
  for (const auto& kv : md) m += str(kv.first) + str(kv.second);
  return rec(0x04, le(id, 2) + le(schema_id, 2) + str(topic) + str("json") + str(m));
}
inline std::string message(uint16_t ch, uint32_t seq, uint64_t t, const std::string& data) {
  return rec(0x05, le(ch, 2) + le(seq, 4) + le(t, 8) + le(t, 8) + data);
}
inline std::string data_end() { return rec(0x0F, le(0, 4)); }
// The Footer (no summary unless summary_start) and the closing magic.
inline std::string footer(uint64_t summary_start = 0, uint32_t crc = 0) {
  return rec(0x02, le(summary_start, 8) + le(0, 8) + le(crc, 4)) + magic();
}
// A complete file without a summary: header, `records`, DataEnd, Footer.
inline std::string plain_file(const std::string& records) { return header() + records + data_end() + footer(); }

// A vector schema as mcakit writes them: one number property per name.
inline std::string vector_schema(const std::vector<std::string>& names) {
  std::string s = R"({"type":"object","properties":{)";
  for (size_t i = 0; i < names.size(); ++i) s += (i ? "," : "") + ("\"" + names[i] + "\":{\"type\":\"number\"}");
  return s + "}}";
}

}  // namespace mca::test::hostile
