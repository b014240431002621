// Test plugin: module types whose constructor or configure() fail the ways plugin authors
// make them fail - a parameter declared twice, an element declared twice, a plain throw.
#include <mca/registry.h>

#include <stdexcept>

namespace {
class ParamTwice : public mca::Module {
  mca::Parameter<double> a{this, "gain", 1.0};
  mca::Parameter<double> b{this, "gain", 2.0};  // the mistake
};
class ElementTwice : public mca::Module {
  mca::SoElement a{this, "x"};
  mca::SoElement b{this, "x"};  // the mistake
};
class ConfigureThrows : public mca::Module {
  void configure() override { throw std::runtime_error("no hardware on this bus"); }
};
}  // namespace
MCA_REGISTER_MODULE(ParamTwice, "test.ParamTwice", "declares parameter 'gain' twice")
MCA_REGISTER_MODULE(ElementTwice, "test.ElementTwice", "declares so.x twice")
MCA_REGISTER_MODULE(ConfigureThrows, "test.ConfigureThrows", "configure() throws")
