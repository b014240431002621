// beside_executable: a path relative to the running executable (mca/part_main.h).
#include <limits.h>
#include <unistd.h>

#include "mca/part_main.h"
#include "mca/paths.h"

namespace mca {

std::string beside_executable(const std::string& relative) {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return relative;
  return resolve_relative(relative, directory_of(std::string(buf, static_cast<size_t>(n))));
}

}  // namespace mca
