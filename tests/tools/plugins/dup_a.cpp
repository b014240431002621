// Test plugin: registers "test.Dup" (so does dup_b.cpp) - loading both must be an error
// that names both libraries.
#include <mca/registry.h>

namespace {
class DupA : public mca::Module {
  mca::SoElement y{this, "y", "", 1.0, "always 1"};
};
}  // namespace
MCA_REGISTER_MODULE(DupA, "test.Dup", "first registration of test.Dup")
