// A launch file of `mca launch`: the parts to run (a part config or any program), their order
// (after:, ready lines), respawning, the stop grace period and the parts' environment; read
// and checked with every error a ConfigError at file:line:column.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "mca/time.h"

namespace mca::tool {

struct LaunchPart {
  std::string name;
  std::vector<std::string> argv;  // program and its arguments, before the command line's extra ones
  bool use_path = false;          // exec: a program name without '/' is looked up in PATH
  bool required = true;
  bool respawn = false;
  int respawn_limit = 3;
  Duration respawn_delay = std::chrono::seconds(1);
  std::string ready;              // a line containing this marks the part ready ("" = ready when started)
  std::vector<size_t> after;      // parts that must be ready before this one starts
};

struct LaunchFile {
  std::string file;
  std::vector<std::pair<std::string, std::string>> env;  // defaults: the caller's environment wins
  Duration grace = std::chrono::seconds(5);
  std::vector<LaunchPart> parts;
};

// Reads and checks `file`; `self` is this program, which runs the parts given by config:.
LaunchFile load_launch_file(const std::string& file, const std::string& self);

// A word as a POSIX shell reads it back, and a command line of such words.
std::string quoted(const std::string& s);
std::string command_line(const std::vector<std::string>& argv);

}  // namespace mca::tool
