// The command line shared by `mca run` and every part executable:
//   PROGRAM [CONFIG] [--duration D | --cycles N] [--set g.m.param=value]... [--plugin LIB]... [--sim-clock]
//           [--realtime] [--trace FILE --probe g.m.so.x ...] [--quiet]
// Exit codes: 0 success, 1 configuration error, 2 usage error, 3 a loop faulted.
#pragma once
#include <string>

namespace mca {

int part_main(int argc, char** argv, const std::string& program, const std::string& default_config);

}  // namespace mca
