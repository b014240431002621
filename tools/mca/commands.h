// Sub-commands of the `mca` tool.
#pragma once
#include <iosfwd>

#include "mca/part.h"

namespace mca::tool {

void write_dot(const Part& part, std::ostream& out);
void list_modules(std::ostream& out, const std::string& only);

}  // namespace mca::tool
