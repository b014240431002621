// tactile.Features: the features of one finger's tactile pad (its sensor matrices side by
// side) from the cells on SI to the named features on SO, every cycle, without allocation.
#include <cstdio>
#include <ostream>

#include "mca/registry.h"
#include "tactile/moments.h"

namespace mca::tactile {

class FeaturesModule : public Module {
 public:
  enum SO : size_t { kContact, kForce, kCogX, kCogY, kCogXmm, kCogYmm, kOrientation, kEccentricity, kCells, kAreaMm2, kM00, kPeak };
  Parameter<int> rows{this, "rows", 7, ParamInfo().range(1, 64).describe("rows of the pad")};
  Parameter<int> cols{this, "cols", 8, ParamInfo().range(1, 64).describe("columns of the pad (two 4-column modules)")};
  Parameter<double> newton_per_count{this, "newton_per_count", 0.001, ParamInfo().min(0).unit("N").describe("force calibration: N per count").runtime()};
  Parameter<double> threshold{this, "threshold", 50, ParamInfo().range(0, 4095).describe("contact threshold (counts)").runtime()};
  Parameter<double> pitch_mm{this, "pitch_mm", 3.8, ParamInfo().min(0.01).unit("mm").describe("cell pitch").runtime()};

  FeaturesModule() {
    declare(VectorKind::kSO, {{"contact", "", 0, "1 when any cell is above the threshold"},
                              {"force", "N", 0, "m00 times the calibration factor"},
                              {"cog_x", "cells", 0, "centre of gravity (eq. 3), column"},
                              {"cog_y", "cells", 0, "row"},
                              {"cog_x_mm", "mm", 0, ""},
                              {"cog_y_mm", "mm", 0, ""},
                              {"orientation", "rad", 0, "major axis angle"},
                              {"eccentricity", "", 0, "0 round .. 1 line"},
                              {"cells", "", 0, "cells in contact"},
                              {"area_mm2", "mm^2", 0, "contact area"},
                              {"m00", "counts", 0, "zeroth moment"},
                              {"peak", "counts", 0, "largest cell"}});
  }
  void configure() override {
    std::vector<ElementSpec> in;
    for (int r = 0; r < rows(); ++r)
      for (int c = 0; c < cols(); ++c) in.push_back({"c" + std::to_string(r) + "_" + std::to_string(c), "counts", 0, ""});
    declare(VectorKind::kSI, in);
  }
  void sense() override {
    TactileParams p{newton_per_count(), threshold(), pitch_mm()};
    TactileFeatures f = compute_features(si().data(), rows(), cols(), p);
    so().set(kContact, f.contact);
    so().set(kForce, f.force);
    so().set(kCogX, f.cog_x);
    so().set(kCogY, f.cog_y);
    so().set(kCogXmm, f.cog_x_mm);
    so().set(kCogYmm, f.cog_y_mm);
    so().set(kOrientation, f.orientation);
    so().set(kEccentricity, f.eccentricity);
    so().set(kCells, f.contact_cells);
    so().set(kAreaMm2, f.contact_area_mm2);
    so().set(kM00, f.m00);
    so().set(kPeak, f.peak);
  }
  // The pad's last features, like the paper's Fig. 6 (d).
  void report(std::ostream& out) const override {
    char line[320];
    std::snprintf(line, sizeof line,
                  "%s: tactile features: %s, force %.3f N, centre of gravity (%.3f, %.3f) cells = (%.2f, %.2f) mm, "
                  "orientation %.3f rad, eccentricity %.3f, contact %d cells = %.1f mm^2\n",
                  path().c_str(), so()[kContact] > 0 ? "contact" : "no contact", so()[kForce], so()[kCogX], so()[kCogY],
                  so()[kCogXmm], so()[kCogYmm], so()[kOrientation], so()[kEccentricity], int(so()[kCells]), so()[kAreaMm2]);
    out << line;
  }
};

}  // namespace mca::tactile

MCA_REGISTER_MODULE(mca::tactile::FeaturesModule, "tactile.Features",
                    "moments (eq. 2), force, centre of gravity (eq. 3), orientation, eccentricity, contact area of a pad")
