// The frame the simulator executables (wsg50_sim, dsacon32_sim, robot_sim) share: their
// command line (a bad option exits 2 with what was wrong, --help prints the usage and the
// options), the start of a simulator that reports what failed, and the run until SIGINT,
// SIGTERM or the end of --seconds.
#pragma once
#include <signal.h>

#include <boost/program_options.hpp>
#include <exception>
#include <functional>
#include <iostream>
#include <string>

namespace mca::tools {

// Parses argv into `vm` (and the variables `opts` names). True to go on; false with `rc` set
// when the program is done: 2 after a bad option ("PROG: what (see --help)" on stderr), 0
// after --help (`usage` and the options on stdout).
bool parse_command_line(const char* prog, int argc, char** argv, const boost::program_options::options_description& opts,
                        const std::string& usage, boost::program_options::variables_map& vm, int& rc);

// Blocks SIGINT and SIGTERM in the calling thread and in every thread it starts from now on,
// so that run_until_stopped() alone receives them; returns the set to wait on.
sigset_t block_stop_signals();

// Calls on_tick(t), t the seconds since the call, every tick_ms until a signal of `set` comes
// or, with seconds > 0, t reaches seconds.
void run_until_stopped(const sigset_t& set, double seconds, int tick_ms, const std::function<void(double)>& on_tick = {});

// Runs `f`; an exception it throws is reported as "PROG: what" on stderr and makes it false.
template <class F>
bool report_failure(const char* prog, F&& f) {
  try {
    f();
    return true;
  } catch (const std::exception& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return false;
  }
}

}  // namespace mca::tools
