// The command line shared by `mca run` and every part executable:
//   PROGRAM [CONFIG] [--duration D | --cycles N] [--set g.m.param=value]... [--plugin LIB]... [--sim-clock]
//           [--realtime] [--trace FILE --probe g.m.so.x ...] [--quiet]
// Exit codes: 0 success, 1 configuration error, 2 usage error, 3 a loop faulted, 4 a module
// faulted (and no loop), 128 + signal when SIGINT (130), SIGTERM (143) or SIGHUP (129) came
// before the part started. SIGINT/SIGTERM/SIGHUP are blocked in the process from the first
// line (they stay blocked on return); once running, the part stops on them and prints the
// summary, and a second one during shutdown is ignored. On the real clock the readiness line
// "mca: running" goes to stderr once every loop runs.
// A part of one's own: int main(int c, char** v) { return mca::part_main(c, v, "my_part", "my.yaml"); }
#pragma once
#include <string>

namespace mca {

int part_main(int argc, char** argv, const std::string& program, const std::string& default_config);

// `relative` taken against the directory of the running executable (/proc/self/exe), as an
// absolute, normal path; `relative` itself when that directory cannot be read. A part finds
// its default config this way (bin/../share/mcakit/config/...), in the build tree and in any
// install prefix alike, so no absolute path of either is built into the executable.
std::string beside_executable(const std::string& relative);

}  // namespace mca
