// The processes below the launcher, read from /proc: the members of a part's process group
// (what a part left behind when it ended) and every descendant (what escaped its group, found
// because the launcher is a child subreaper), so that `mca launch` ends them and says which.
#pragma once
#include <sys/types.h>

#include <string>
#include <vector>

namespace mca::tool {

struct ProcessInfo {
  pid_t pid = 0, ppid = 0, pgid = 0;
  char state = '?';
  std::string name;  // the command's name (comm)
};

// Every live process (zombies left out).
std::vector<ProcessInfo> live_processes();
// The live members of process group `pgid`.
std::vector<ProcessInfo> group_members(pid_t pgid);
// The live descendants of `root`, children before their children, leaving out `except`.
std::vector<ProcessInfo> descendants(pid_t root, pid_t except = 0);
// "pid 12 (sleep), pid 13 (sh)".
std::string describe(const std::vector<ProcessInfo>& ps);

}  // namespace mca::tool
