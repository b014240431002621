// Sub-commands of the `mca` tool.
#pragma once
#include <iosfwd>

#include "mca/part.h"

namespace mca::tool {

void write_dot(const Part& part, std::ostream& out);
void list_modules(std::ostream& out, const std::string& only);
int render_scene(int argc, char** argv);
int stereo_match(int argc, char** argv);
int calibrate(int argc, char** argv);

}  // namespace mca::tool
