#include "vision/input_limits.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace fs = std::filesystem;

namespace mca::vision {

Status check_input_file(const std::string& path, uintmax_t max_bytes, const std::string& what) {
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);  // follows symlinks; does not open the file
  if (ec || !fs::exists(st)) return Status::error(what + " '" + path + "' does not exist");
  switch (st.type()) {
    case fs::file_type::regular: break;
    case fs::file_type::directory: return Status::error(what + " '" + path + "' is a directory, not a file");
    case fs::file_type::fifo: return Status::error(what + " '" + path + "' is a FIFO (named pipe), not a regular file");
    case fs::file_type::character:
    case fs::file_type::block: return Status::error(what + " '" + path + "' is a device, not a regular file");
    case fs::file_type::socket: return Status::error(what + " '" + path + "' is a socket, not a regular file");
    default: return Status::error(what + " '" + path + "' is not a regular file");
  }
  uintmax_t size = fs::file_size(path, ec);
  if (ec) return Status::error("cannot read " + what + " '" + path + "': " + ec.message());
  if (size > max_bytes)
    return Status::error(what + " '" + path + "' is " + std::to_string(size) + " bytes, more than the limit of " + std::to_string(max_bytes));
  return {};
}

Status check_text_file(const std::string& path, uintmax_t max_bytes, const std::string& what) {
  if (Status file = check_input_file(path, max_bytes, what); !file) return file;
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::error("cannot read " + what + " '" + path + "'");
  char buf[65536];
  uintmax_t offset = 0;
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i)
      if (buf[i] == '\0')
        return Status::error(what + " '" + path + "' is not a text file (a NUL byte at offset " + std::to_string(offset + uintmax_t(i)) + ")");
    offset += uintmax_t(n);
  }
  return {};
}

Status check_output_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st) || st.type() == fs::file_type::regular) return {};
  if (st.type() == fs::file_type::directory) return Status::error("cannot write " + what + " '" + path + "': it is a directory");
  if (st.type() == fs::file_type::fifo) return Status::error("cannot write " + what + " '" + path + "': it is a FIFO (named pipe), not a regular file");
  return Status::error("cannot write " + what + " '" + path + "': it is not a regular file");
}

namespace {
uint32_t be16(const unsigned char* p) { return uint32_t(p[0]) << 8 | p[1]; }
uint32_t be32(const unsigned char* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }
uint32_t le16(const unsigned char* p) { return uint32_t(p[1]) << 8 | p[0]; }
uint32_t le24(const unsigned char* p) { return uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | p[0]; }
uint32_t le32(const unsigned char* p) { return uint32_t(p[3]) << 24 | uint32_t(p[2]) << 16 | uint32_t(p[1]) << 8 | p[0]; }
cv::Size clamp_size(uint64_t w, uint64_t h) {  // keep huge values huge but representable
  const uint64_t big = uint64_t(1) << 30;
  return {int(std::min(w, big)), int(std::min(h, big))};
}
}  // namespace

bool image_header_size(const std::string& path, cv::Size& size) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  unsigned char h[32] = {0};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const std::streamsize n = in.gcount();
  if (n >= 24 && h[0] == 0x89 && h[1] == 'P' && h[2] == 'N' && h[3] == 'G') {  // IHDR first
    size = clamp_size(be32(h + 16), be32(h + 20));
    return true;
  }
  if (n >= 26 && h[0] == 'B' && h[1] == 'M') {
    int32_t w = int32_t(le32(h + 18)), ht = int32_t(le32(h + 22));
    size = clamp_size(uint64_t(std::llabs(w)), uint64_t(std::llabs(ht)));
    return true;
  }
  if (n >= 10 && h[0] == 'G' && h[1] == 'I' && h[2] == 'F') {
    size = clamp_size(le16(h + 6), le16(h + 8));
    return true;
  }
  if (n >= 30 && std::equal(h, h + 4, "RIFF") && std::equal(h + 8, h + 12, "WEBP")) {
    if (std::equal(h + 12, h + 16, "VP8X")) size = clamp_size(le24(h + 24) + 1, le24(h + 27) + 1);
    else if (std::equal(h + 12, h + 16, "VP8L")) {
      uint32_t b = le32(h + 21);
      size = clamp_size((b & 0x3fff) + 1, ((b >> 14) & 0x3fff) + 1);
    } else if (std::equal(h + 12, h + 16, "VP8 ")) size = clamp_size(le16(h + 26) & 0x3fff, le16(h + 28) & 0x3fff);
    else return false;
    return true;
  }
  if (n >= 3 && h[0] == 'P' && h[1] >= '1' && h[1] <= '7') {  // PNM: "P5 # comment\n W H ..."
    in.clear();
    in.seekg(2);
    uint64_t v[2];
    for (int k = 0; k < 2; ++k) {
      int c = in.get();
      while (c != EOF && (std::isspace(c) || c == '#')) {
        if (c == '#')
          for (int i = 0; c != '\n' && c != EOF && i < 4096; ++i) c = in.get();
        c = in.get();
      }
      if (!std::isdigit(c)) return false;
      v[k] = 0;
      for (int i = 0; std::isdigit(c) && i < 12; ++i, c = in.get()) v[k] = v[k] * 10 + uint64_t(c - '0');
    }
    size = clamp_size(v[0], v[1]);
    return true;
  }
  if (n >= 4 && h[0] == 0xFF && h[1] == 0xD8) {  // JPEG: walk the segments to a SOFn
    in.clear();
    in.seekg(2);
    for (int seg = 0; seg < 4096; ++seg) {
      unsigned char m[2];
      if (!in.read(reinterpret_cast<char*>(m), 2) || m[0] != 0xFF) return false;
      while (m[1] == 0xFF)
        if (!in.read(reinterpret_cast<char*>(m + 1), 1)) return false;
      if (m[1] == 0xD8 || m[1] == 0x01 || (m[1] >= 0xD0 && m[1] <= 0xD7)) continue;  // no length
      unsigned char len[2];
      if (!in.read(reinterpret_cast<char*>(len), 2)) return false;
      const uint32_t L = be16(len);
      if (L < 2) return false;
      if (m[1] >= 0xC0 && m[1] <= 0xCF && m[1] != 0xC4 && m[1] != 0xC8 && m[1] != 0xCC) {
        unsigned char sof[5];
        if (!in.read(reinterpret_cast<char*>(sof), 5)) return false;
        size = clamp_size(be16(sof + 3), be16(sof + 1));
        return true;
      }
      in.seekg(std::streamoff(L - 2), std::ios::cur);
    }
    return false;
  }
  return false;
}

Status check_image_size(cv::Size s, const std::string& what) {
  if (s.width <= 0 || s.height <= 0) return Status::error(what + " has no pixels (" + std::to_string(s.width) + "x" + std::to_string(s.height) + ")");
  if (s.width > limits::kMaxImageSide || s.height > limits::kMaxImageSide ||
      double(s.width) * double(s.height) > limits::kMaxImagePixels)
    return Status::error(what + " is " + std::to_string(s.width) + "x" + std::to_string(s.height) + " pixels, larger than the limit of " +
                         std::to_string(limits::kMaxImageSide) + " px a side and " + std::to_string(int(limits::kMaxImagePixels / 1e6)) + " Mpx");
  return {};
}

Result<cv::Mat> read_image(const std::string& path, int flags, const std::string& what) {
  if (Status file = check_input_file(path, limits::kMaxImageFileBytes, what); !file) return file;
  cv::Size header;
  if (image_header_size(path, header))
    if (Status size = check_image_size(header, what + " '" + path + "'"); !size) return size;
  cv::Mat m;
  try {
    m = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    return Status::error(what + " '" + path + "' cannot be decoded: " + e.what());
  }
  if (m.empty()) return Status::error(what + " '" + path + "' cannot be read as an image");
  if (Status size = check_image_size(m.size(), what + " '" + path + "'"); !size) return size;
  return m;
}

Status check_number(double v, double lo, double hi) {
  if (std::isnan(v)) return Status::error("is not a number");
  if (std::isinf(v) || std::abs(v) > 1e15) return Status::error("is too large");
  if (v < lo || v > hi) {
    std::ostringstream s;
    s << "must be in [" << lo << ", " << hi << "]";
    return Status::error(s.str());
  }
  return {};
}

}  // namespace mca::vision
