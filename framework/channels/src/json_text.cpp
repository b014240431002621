// JSON text and base64 (mca/channels.h), for the encoders of channels and board codecs.
#include <charconv>
#include <cmath>
#include <cstring>

#include "mca/channels.h"

namespace mca {

void append_json_string(std::string& out, std::string_view s) {
  static const char* hex = "0123456789abcdef";
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          out += "\\u00";
          out += hex[c >> 4];
          out += hex[c & 15];
        } else {
          out += char(c);
        }
    }
  }
  out += '"';
}

void append_json_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  out.append(buf, r.ptr);
}

void append_json_numbers(std::string& out, std::initializer_list<std::pair<const char*, double>> fields) {
  out += '{';
  for (const auto& [k, v] : fields) {
    if (out.back() != '{') out += ',';
    out += '"';
    out += k;
    out += "\":";
    append_json_number(out, v);
  }
  out += '}';
}

static const char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64_encode(const unsigned char* d, size_t n) {
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < n; i += 3) {
    uint32_t v = uint32_t(d[i]) << 16 | uint32_t(d[i + 1]) << 8 | d[i + 2];
    out += kB64[v >> 18];
    out += kB64[(v >> 12) & 63];
    out += kB64[(v >> 6) & 63];
    out += kB64[v & 63];
  }
  if (i + 1 == n) {
    uint32_t v = uint32_t(d[i]) << 16;
    out += kB64[v >> 18];
    out += kB64[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == n) {
    uint32_t v = uint32_t(d[i]) << 16 | uint32_t(d[i + 1]) << 8;
    out += kB64[v >> 18];
    out += kB64[(v >> 12) & 63];
    out += kB64[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

bool base64_decode(std::string_view t, std::string& out) {
  out.clear();
  if (t.size() % 4) return false;
  int8_t map[256];
  std::memset(map, -1, sizeof map);
  for (int i = 0; i < 64; ++i) map[uint8_t(kB64[i])] = int8_t(i);
  out.reserve(t.size() / 4 * 3);
  for (size_t i = 0; i < t.size(); i += 4) {
    int pad = 0;
    uint32_t v = 0;
    for (size_t k = 0; k < 4; ++k) {
      char c = t[i + k];
      if (c == '=' && i + 4 == t.size() && k >= 2) {
        ++pad;
        v <<= 6;
        continue;
      }
      if (pad || map[uint8_t(c)] < 0) return false;
      v = v << 6 | uint32_t(map[uint8_t(c)]);
    }
    out += char(v >> 16);
    if (pad < 2) out += char((v >> 8) & 255);
    if (pad < 1) out += char(v & 255);
  }
  return true;
}

}  // namespace mca
