// The config files a part was loaded from (the main file and its includes, as named), kept
// by load_part in the part's extension slot: what a writer of the part (a recording) must
// never write over.
#pragma once
#include <string>
#include <vector>

#include "mca/part.h"

namespace mca {

struct ConfigFiles : PartExtension {
  std::vector<std::string> files;
};

}  // namespace mca
