// Files of the source tree for tests (configs, calibration, scenes): the tests belong to
// the tree, the framework library does not know it.
#pragma once
#include <string>

namespace mca::test {

// MCA_SOURCE_DIR "/" + relative path.
inline std::string source_path(const std::string& relative) { return std::string(MCA_SOURCE_DIR) + "/" + relative; }

}  // namespace mca::test
