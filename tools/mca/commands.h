// Sub-commands of the `mca` tool.
#pragma once
#include <boost/program_options.hpp>
#include <functional>
#include <iosfwd>
#include <string>

#include "mca/part.h"

namespace mca::tool {

// The command line of a sub-command: options plus at most one positional argument. Prints
// "CMD: what is wrong" and returns false on a bad command line (exit code 2).
bool parse_args(int argc, char** argv, const boost::program_options::options_description& opts, const char* positional_name,
                std::string* positional, boost::program_options::variables_map& vm, const std::string& cmd);
// Runs `body`; a ConfigError or other exception becomes its message on stderr and exit code 1.
int guarded(const std::string& cmd, const std::function<int()>& body);

void write_dot(const Part& part, std::ostream& out);
// Lists module types (all, or `only`) as text or Markdown; returns 1 when a type failed to
// instantiate or two libraries registered one name (reported on `err`), else 0.
int list_modules(std::ostream& out, std::ostream& err, const std::string& only, bool markdown);
// The vision commands, in their own library (vision_commands.cpp): render-scene, stereo-match
// and calibrate need OpenCV, the other commands must start without it.
int render_scene(int argc, char** argv);
int stereo_match(int argc, char** argv);
int calibrate(int argc, char** argv);
// Lists the module libraries with the type names they register (mca/on_demand.h); called
// before any config is loaded. Then runs a vision command `name` from its library.
void add_on_demand_libraries();
int run_vision_command(const std::string& name, int argc, char** argv);
int mcap_command(int argc, char** argv);  // mca mcap info|echo|recover
int live_command(int argc, char** argv);  // mca live list|echo|get|set
int launch_command(int argc, char** argv);  // mca launch FILE [-- ARGS]: several parts, supervised

}  // namespace mca::tool
