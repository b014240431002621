// The supervisor of `mca launch`: runs the parts of a launch file as child processes, each in
// a process group of its own, its lines prefixed with `[name] `; when a required part ends the
// others are stopped (SIGINT, after the grace period SIGTERM, then SIGKILL); SIGINT, SIGTERM and
// SIGHUP to the launcher are forwarded to every part. One poll loop over the children's pipes
// and a signalfd (SIGCHLD and the stop signals); every wait has a deadline, none is a fixed sleep.
#pragma once
#include <string>
#include <vector>

#include "launch_file.h"

namespace mca::tool {

// Runs every part of `lf` (with `extra` after each one's own arguments) until all have ended;
// returns the exit code of the first part that failed for good, else 0.
int supervise(const LaunchFile& lf, const std::vector<std::string>& extra, Duration grace);

}  // namespace mca::tool
