// example.Scale: so.y = factor * si.x, and a report line at the end of the run.
#include <mca/registry.h>

#include <ostream>

class Scale : public mca::Module {
 public:
  mca::Parameter<double> factor{this, "factor", 2.0, mca::ParamInfo().runtime().describe("gain")};
  Scale() {
    declare(mca::VectorKind::kSI, {{"x", "", 0, ""}});
    declare(mca::VectorKind::kSO, {{"y", "", 0, ""}});
  }
  void sense() override {
    so().set(0, factor() * si()[0]);
    ++calls_;
  }
  void report(std::ostream& out) const override { out << path() << ": plugin ran " << calls_ << " times, y = " << so()[0] << "\n"; }

 private:
  long calls_ = 0;
};

MCA_REGISTER_MODULE(Scale, "example.Scale", "out-of-tree example: y = factor * x")
