#include "mca/say.h"

#include <unistd.h>

#include <cerrno>
#include <mutex>
#include <string>

namespace mca {

void say_line(std::string_view line) {
  std::string whole(line);
  if (whole.empty() || whole.back() != '\n') whole += '\n';
  static std::mutex m;  // orders lines longer than PIPE_BUF among themselves
  std::lock_guard<std::mutex> lock(m);
  const char* p = whole.data();
  size_t left = whole.size();
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;  // stderr closed or broken: nothing else to tell it to
    }
    p += n;
    left -= size_t(n);
  }
}

}  // namespace mca
