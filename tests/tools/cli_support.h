// Running the project's executables from tests: output (stdout and stderr) and exit code.
#pragma once
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "support/slowdown.h"

namespace mca::test {

struct Result {
  int code;
  std::string out;
};

// Runs `cmd` through the shell in the source folder.
inline Result run(const std::string& cmd) {
  std::string full = "cd " + std::string(MCA_SOURCE_DIR) + " && " + cmd + " 2>&1";
  FILE* p = popen(full.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// A shell prefix that bounds a child's memory to `kb` KiB: `ulimit -v` normally; under
// AddressSanitizer, which reserves terabytes of address space, ASan's own RSS limit. Under
// ThreadSanitizer, which re-execs itself with an unlimited address space and fails when it
// cannot (so `ulimit -v` would stop every child before main): `ulimit -d`, the data limit
// (private writable mappings, TSan's shadow among them), set to what this process, built the
// same way, holds plus twice `kb` (TSan's allocator keeps more per block; the shadow of the
// heap lies in the reserve already counted).
inline std::string memory_limit(size_t kb) {
#if defined(__SANITIZE_ADDRESS__)
  return "ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}hard_rss_limit_mb=" + std::to_string(kb / 1024) + " ";
#elif defined(__SANITIZE_THREAD__)
  std::ifstream status("/proc/self/status");
  size_t reserved_kb = 0;
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmData:", 0) == 0) reserved_kb = std::stoull(line.substr(7));
  return "ulimit -d " + std::to_string(reserved_kb + 2 * kb) + "; ";
#else
  return "ulimit -v " + std::to_string(kb) + "; ";
#endif
}

}  // namespace mca::test
