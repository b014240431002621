// Start-up time of the `mca` tool against floors measured in the same rounds: `/bin/true` and
// a bare C++ main (startup_floor_main: iostream, nothing else). Each round runs every command
// once (posix_spawn, output to /dev/null, wait), in an order that rotates from round to round,
// after a few warm-up runs; the lines are the per-round medians (paired_ratio.h). Targets:
// `mca --help` and `mca check config/axis_part.yaml` in at most 50 ms each.
//   bench_startup [--rounds N]   (default 41)
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "paired_ratio.h"

extern char** environ;

namespace {

struct Command {
  const char* label;
  std::vector<std::string> argv;
};

// Wall time of one run in ms, from spawn to its exit; a failed run ends the benchmark.
double run_ms(const Command& c) {
  std::vector<char*> argv;
  for (const auto& a : c.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "bench_startup: cannot start %s\n", argv[0]);
    std::exit(2);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  const auto t1 = std::chrono::steady_clock::now();
  posix_spawn_file_actions_destroy(&fa);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "bench_startup: '%s' failed (status %d)\n", c.label, status);
    std::exit(2);
  }
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 41;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) {
      rounds = std::atoi(argv[++i]);
    } else {
      std::printf("Usage: bench_startup [--rounds N]\nStart-up of mca --help and mca check against /bin/true and a bare C++ main.\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  if (chdir(MCA_SOURCE_DIR) != 0) return 2;
  const std::vector<Command> cmds = {
      {"/bin/true", {"/bin/true"}},
      {"bare C++ main", {MCA_BARE_MAIN}},
      {"mca --help", {MCA_TOOL, "--help"}},
      {"mca check config/axis_part.yaml", {MCA_TOOL, "check", "config/axis_part.yaml"}},
  };
  for (int w = 0; w < 3; ++w)
    for (const auto& c : cmds) run_ms(c);  // warm caches
  std::vector<std::vector<double>> ms(cmds.size());
  for (int r = 0; r < rounds; ++r)
    for (size_t k = 0; k < cmds.size(); ++k) {
      const size_t i = (k + size_t(r)) % cmds.size();
      ms[i].push_back(run_ms(cmds[i]));
    }
  using mca::bench::PairedLine;
  std::vector<PairedLine> lines;
  for (size_t i = 2; i < cmds.size(); ++i) {
    PairedLine vs_true(std::string(cmds[i].label) + " / true", "ms", std::nullopt);
    PairedLine vs_bare(std::string(cmds[i].label) + " / bare main", "ms", std::nullopt);
    PairedLine absolute(std::string(cmds[i].label) + " (ms)", "ms", 50.0, PairedLine::Compare::kDifference);
    for (int r = 0; r < rounds; ++r) {
      vs_true.add(ms[i][size_t(r)], ms[0][size_t(r)]);
      vs_bare.add(ms[i][size_t(r)], ms[1][size_t(r)]);
      absolute.add(ms[i][size_t(r)], 0);
    }
    lines.push_back(vs_true);
    lines.push_back(vs_bare);
    lines.push_back(absolute);
  }
  PairedLine bare("bare C++ main / true", "ms", std::nullopt);
  for (int r = 0; r < rounds; ++r) bare.add(ms[1][size_t(r)], ms[0][size_t(r)]);
  lines.insert(lines.begin(), bare);
  std::printf("start-up, %d rounds (absolute lines: the time itself against 50 ms)\n", rounds);
  return mca::bench::print_paired(lines, "ratio|ms") == 0 ? 0 : 1;
}
