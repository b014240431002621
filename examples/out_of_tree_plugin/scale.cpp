// example.Scale, a module type that lives outside the mcakit tree: so.y = factor * si.x,
// and a report line at the end of the run. Nothing here differs from an in-tree module;
// only the build (CMakeLists.txt) and the loading (`plugins:` in part.yaml) do.
#include <mca/registry.h>

#include <ostream>

class Scale : public mca::Module {
 public:
  mca::Parameter<double> factor{this, "factor", 2.0, mca::ParamInfo().runtime().describe("gain")};
  mca::SiElement x{this, "x", "", 0, "input"};
  mca::SoElement y{this, "y", "", 0, "factor * x"};
  void sense() override {
    y.set(factor() * x());
    ++calls_;
  }
  void report(std::ostream& out) const override { out << path() << ": plugin ran " << calls_ << " times, y = " << y() << "\n"; }

 private:
  long calls_ = 0;
};

// Runs when the library is loaded: `type: example.Scale` becomes known to the part.
MCA_REGISTER_MODULE(Scale, "example.Scale", "out-of-tree example: y = factor * x")
