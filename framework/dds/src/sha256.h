// SHA-256 (FIPS 180-4), small and dependency-free: what ROS 2's type hash (REP 2011, RIHS01)
// is made of. Not for secrets: no constant-time care.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace mca {
namespace dds_detail {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, size_t n);
  std::array<uint8_t, 32> finish();  // the digest; the object is spent

 private:
  void block(const uint8_t* p);
  std::array<uint32_t, 8> h_;
  std::array<uint8_t, 64> buf_{};
  size_t used_ = 0;
  uint64_t bits_ = 0;
};

// The digest of `text` as 64 lowercase hex digits.
std::string sha256_hex(const std::string& text);

}  // namespace dds_detail
}  // namespace mca
