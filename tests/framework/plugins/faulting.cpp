// Test plugin: a module whose sense() throws every cycle (a module fault, not a loop fault).
#include <mca/registry.h>

#include <stdexcept>

namespace {
class ThrowsInSense : public mca::Module {
  mca::SoElement x{this, "x"};
  void sense() override { throw std::runtime_error("the sensor is on fire"); }
};
}  // namespace
MCA_REGISTER_MODULE(ThrowsInSense, "test.ThrowsInSense", "sense() throws every cycle")
