// mca launch FILE [-- ARGS]: several parts, supervised, in the manner of `ros2 launch`; each
// part of the launch file (launch_file.h) runs as a child process (`mca run CONFIG ARGS` from
// this very binary, or any command) under the supervisor (launch_supervisor.h).
#include <stdlib.h>

#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "launch_file.h"
#include "launch_supervisor.h"
#include "mca/time.h"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace mca::tool {
namespace {

// The environment of the parts: the file's env: where the caller has not set the variable.
void apply_env(const LaunchFile& lf, bool dry_run) {
  for (const auto& kv : lf.env) {
    const char* have = getenv(kv.first.c_str());
    if (dry_run)
      std::cout << (have ? "# " + kv.first + " from the environment (wins over the launch file's " + quoted(kv.second) + "):\n" +
                               kv.first + "=" + quoted(have)
                         : kv.first + "=" + quoted(kv.second))
                << "\n";
    else if (!have)
      setenv(kv.first.c_str(), kv.second.c_str(), 0);
  }
}

const char* kHelp =
    "Usage: mca launch FILE [--dry-run] [--grace DURATION] [-- ARGS...]\n"
    "Starts the parts of a launch file, each in a process group of its own, prefixes their lines\n"
    "with [name], watches them and stops them together:\n"
    "  - when a required part ends (every part is required unless it says required: false), the\n"
    "    others get SIGINT, after the grace period SIGTERM, after another SIGKILL;\n"
    "  - SIGINT (Ctrl-C), SIGTERM, SIGHUP, SIGQUIT, SIGUSR1 or SIGUSR2 to mca launch stop every\n"
    "    part (SIGINT first); a second one escalates at once; SIGTSTP (Ctrl-Z) and SIGCONT are\n"
    "    passed on, so the parts stop and go on with the launcher;\n"
    "  - what a part leaves behind in its process group is killed when it ends, and whatever\n"
    "    escaped its group (the launcher is their subreaper) when the launcher ends; both said;\n"
    "  - a part with respawn: true is started again when it ends (respawn_limit times, the delay\n"
    "    doubling from respawn_delay, at most 60 s).\n"
    "ARGS after -- go to every part, after its own args, e.g. -- --duration 6s --domain 7.\n"
    "Exit code: the first part's that failed for good (128 + signal when killed), else that of\n"
    "the required part whose end stopped the others, else 0;\n"
    "1 for an error in the launch file, 2 for a bad command line.\n\n"
    "A launch file (paths relative to its folder; ${dir} is that folder):\n"
    "  launch:\n"
    "    env: {CYCLONEDDS_URI: \"file://${dir}/dds/loopback.xml\"}  # unless set in the environment\n"
    "    grace: 5s                          # SIGINT -> SIGTERM -> SIGKILL steps (default 5 s)\n"
    "    parts:\n"
    "      - {name: hand, config: hand_part.yaml}          # runs: mca run hand_part.yaml\n"
    "      - {name: vision, config: vision_part.yaml, args: [--set, vision.overlay.every_n=0],\n"
    "         after: [hand]}                # starts when hand says its ready line\n"
    "      - {name: logger, exec: [sh, -c, \"...\"], required: false, respawn: true,\n"
    "         respawn_limit: 3, respawn_delay: 1s}\n"
    "  A part's ready line (ready:) is 'mca: running' for config: parts; exec: parts are ready\n"
    "  when started unless they name one.\n\n";

}  // namespace

int launch_command(int argc, char** argv) {
  const std::string cmd = "mca launch";
  std::vector<std::string> extra;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--") {
      extra.assign(argv + i + 1, argv + argc);
      argc = i;
      break;
    }
  po::options_description opts("Options");
  std::string grace_text;
  opts.add_options()("help,h", "show this help")("dry-run", "print the environment and the commands, start nothing")(
      "grace", po::value(&grace_text), "time a part gets for each stop step (overrides the file's grace:), e.g. 2s");
  std::string file;
  po::variables_map vm;
  if (!parse_args(argc, argv, opts, "file", &file, vm, cmd)) return 2;
  if (vm.count("help")) {
    std::cout << kHelp << opts;
    return 0;
  }
  if (file.empty()) {
    std::cerr << cmd << ": no launch file given\n(see " << cmd << " --help)\n";
    return 2;
  }
  Duration grace{-1};
  if (vm.count("grace")) {
    try {
      grace = parse_duration(grace_text);
    } catch (const std::exception& e) {
      std::cerr << cmd << ": --grace: " << e.what() << "\n";
      return 2;
    }
  }
  return guarded(cmd, [&] {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw std::runtime_error("cannot find this program (/proc/self/exe): " + ec.message());
    LaunchFile lf = load_launch_file(file, self.string());
    if (grace >= Duration(0)) lf.grace = grace;
    if (vm.count("dry-run")) {
      apply_env(lf, true);
      for (const auto& p : lf.parts) {
        std::vector<std::string> a = p.argv;
        a.insert(a.end(), extra.begin(), extra.end());
        std::cout << "[" << p.name << "] " << command_line(a) << "\n";
      }
      return 0;
    }
    apply_env(lf, false);
    return supervise(lf, extra, lf.grace);
  });
}

}  // namespace mca::tool
