// The command line shared by `mca run` and every part executable:
//   PROGRAM [CONFIG] [--duration D | --cycles N] [--set g.m.param=value]... [--plugin LIB]... [--sim-clock]
//           [--realtime] [--trace FILE --probe g.m.so.x ...] [--quiet]
// Exit codes: 0 success, 1 configuration error, 2 usage error, 3 a loop faulted, 4 a module
// faulted (and no loop), 128 + signal when SIGINT (130), SIGTERM (143) or SIGHUP (129) came
// before the part started. SIGINT/SIGTERM/SIGHUP are blocked in the process from the first
// line (they stay blocked on return); once running, the part stops on them and prints the
// summary, and a second one during shutdown is ignored. On the real clock the readiness line
// "mca: running" goes to stderr once every loop runs.
#pragma once
#include <string>

namespace mca {

int part_main(int argc, char** argv, const std::string& program, const std::string& default_config);

}  // namespace mca
