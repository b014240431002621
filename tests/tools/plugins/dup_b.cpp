// Test plugin: registers "test.Dup" a second time (see dup_a.cpp).
#include <mca/registry.h>

namespace {
class DupB : public mca::Module {
  mca::SoElement y{this, "y", "", 2.0, "always 2"};
};
}  // namespace
MCA_REGISTER_MODULE(DupB, "test.Dup", "second registration of test.Dup")
