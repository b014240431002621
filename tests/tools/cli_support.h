// Running the project's executables from tests: output (stdout and stderr) and exit code.
#pragma once
#include <sys/wait.h>

#include <cstdio>
#include <string>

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

}  // namespace mca::test
