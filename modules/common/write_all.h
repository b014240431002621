// Writes a whole buffer to a device link's file descriptor (a socket or a pseudo-terminal),
// however many write() calls it takes; false once the link is gone. Header only and private
// to the module libraries' sources.
#pragma once
#include <unistd.h>

#include <cstddef>
#include <cstdint>

namespace mca::device {

inline bool write_all(int fd, const uint8_t* data, size_t n) {
  size_t off = 0;
  while (off < n) {
    const ssize_t w = write(fd, data + off, n - off);
    if (w <= 0) return false;
    off += size_t(w);
  }
  return true;
}

}  // namespace mca::device
