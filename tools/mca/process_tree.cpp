// The processes below the launcher, read from /proc (process_tree.h).
#include "process_tree.h"

#include <dirent.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace mca::tool {
namespace {

// /proc/PID/stat: "pid (comm) state ppid pgrp ..."; comm may hold spaces and parentheses.
bool read_stat(pid_t pid, ProcessInfo& p) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(in, text)) return false;
  const size_t open = text.find('('), close = text.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) return false;
  p.pid = pid;
  p.name = text.substr(open + 1, close - open - 1);
  std::istringstream rest(text.substr(close + 1));
  long ppid = 0, pgid = 0;
  if (!(rest >> p.state >> ppid >> pgid)) return false;
  p.ppid = pid_t(ppid);
  p.pgid = pid_t(pgid);
  return true;
}

}  // namespace

std::vector<ProcessInfo> live_processes() {
  std::vector<ProcessInfo> out;
  DIR* d = opendir("/proc");
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    char* end = nullptr;
    const long pid = std::strtol(e->d_name, &end, 10);
    if (pid <= 0 || *end != '\0') continue;
    ProcessInfo p;
    if (read_stat(pid_t(pid), p) && p.state != 'Z' && p.state != 'X') out.push_back(p);
  }
  closedir(d);
  return out;
}

std::vector<ProcessInfo> group_members(pid_t pgid) {
  std::vector<ProcessInfo> out;
  for (const auto& p : live_processes())
    if (p.pgid == pgid) out.push_back(p);
  return out;
}

std::vector<ProcessInfo> descendants(pid_t root, pid_t except) {
  const std::vector<ProcessInfo> all = live_processes();
  std::vector<ProcessInfo> out;
  std::vector<pid_t> parents{root};
  for (size_t i = 0; i < parents.size() && out.size() < all.size(); ++i)
    for (const auto& p : all)
      if (p.ppid == parents[i] && p.pid != except) {
        out.push_back(p);
        parents.push_back(p.pid);
      }
  return out;
}

std::string describe(const std::vector<ProcessInfo>& ps) {
  std::string s;
  for (const auto& p : ps) s += (s.empty() ? "" : ", ") + std::string("pid ") + std::to_string(p.pid) + " (" + p.name + ")";
  return s;
}

}  // namespace mca::tool
