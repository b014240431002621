// tactile.Features: the features of one finger's tactile pad (its sensor matrices side by
// side) from the cells on SI to the named features on SO, every cycle, without allocation.
#include <cstdio>
#include <ostream>

#include "mca/registry.h"
#include "tactile/moments.h"

namespace mca::tactile {

class FeaturesModule : public Module {
 public:
  SiBlock cells_in{this};  // rows x cols cells c<row>_<col>, declared in configure()
  SoElement contact{this, "contact", "", 0, "1 when any cell is above the threshold"};
  SoElement force{this, "force", "N", 0, "m00 times the calibration factor"};
  SoElement cog_x{this, "cog_x", "cells", 0, "centre of gravity (eq. 3), column"};
  SoElement cog_y{this, "cog_y", "cells", 0, "row"};
  SoElement cog_x_mm{this, "cog_x_mm", "mm", 0, ""};
  SoElement cog_y_mm{this, "cog_y_mm", "mm", 0, ""};
  SoElement orientation{this, "orientation", "rad", 0, "major axis angle"};
  SoElement eccentricity{this, "eccentricity", "", 0, "0 round .. 1 line"};
  SoElement cells{this, "cells", "", 0, "cells in contact"};
  SoElement area_mm2{this, "area_mm2", "mm^2", 0, "contact area"};
  SoElement m00{this, "m00", "counts", 0, "zeroth moment"};
  SoElement peak{this, "peak", "counts", 0, "largest cell"};

  Parameter<int> rows{this, "rows", 7, ParamInfo().range(1, 64).describe("rows of the pad")};
  Parameter<int> cols{this, "cols", 8, ParamInfo().range(1, 64).describe("columns of the pad (two 4-column modules)")};
  Parameter<double> newton_per_count{this, "newton_per_count", 0.001, ParamInfo().min(0).unit("N/count").describe("force calibration").runtime()};
  Parameter<double> threshold_counts{this, "threshold_counts", 50, ParamInfo().range(0, 4095).unit("counts").describe("contact threshold: a cell above it is in contact").runtime()};
  Parameter<double> pitch_mm{this, "pitch_mm", 3.8, ParamInfo().min(0.01).unit("mm").describe("cell pitch").runtime()};

  void configure() override {
    std::vector<ElementSpec> in;
    for (int r = 0; r < rows(); ++r)
      for (int c = 0; c < cols(); ++c) in.push_back({"c" + std::to_string(r) + "_" + std::to_string(c), "counts", 0, ""});
    cells_in.declare(std::move(in), "cells");
  }
  void sense() override {
    TactileParams p{newton_per_count(), threshold_counts(), pitch_mm()};
    TactileFeatures f = compute_features(cells_in.data(), rows(), cols(), p);
    contact.set(f.contact);
    force.set(f.force);
    cog_x.set(f.cog_x);
    cog_y.set(f.cog_y);
    cog_x_mm.set(f.cog_x_mm);
    cog_y_mm.set(f.cog_y_mm);
    orientation.set(f.orientation);
    eccentricity.set(f.eccentricity);
    cells.set(f.contact_cells);
    area_mm2.set(f.contact_area_mm2);
    m00.set(f.m00);
    peak.set(f.peak);
  }
  // The pad's last features, like the paper's Fig. 6 (d).
  void report(std::ostream& out) const override {
    char line[320];
    std::snprintf(line, sizeof line,
                  "%s: tactile features: %s, force %.3f N, centre of gravity (%.3f, %.3f) cells = (%.2f, %.2f) mm, "
                  "orientation %.3f rad, eccentricity %.3f, contact %d cells = %.1f mm^2\n",
                  path().c_str(), contact() > 0 ? "contact" : "no contact", force(), cog_x(), cog_y(), cog_x_mm(), cog_y_mm(),
                  orientation(), eccentricity(), int(cells()), area_mm2());
    out << line;
  }
};

}  // namespace mca::tactile

MCA_REGISTER_MODULE(mca::tactile::FeaturesModule, "tactile.Features",
                    "moments (eq. 2), force, centre of gravity (eq. 3), orientation, eccentricity, contact area of a pad")
