#include "tactile/moments.h"

#include <cmath>

namespace mca::tactile {

TactileFeatures compute_features(const double* cells, int rows, int cols, const TactileParams& p) {
  TactileFeatures f;
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      const double v = cells[y * cols + x];
      if (v > f.peak) f.peak = v;
      if (!(v > p.threshold)) continue;
      ++f.contact_cells;
      f.m00 += v;
      f.m10 += v * x;
      f.m01 += v * y;
      f.m20 += v * x * x;
      f.m02 += v * y * y;
      f.m11 += v * x * y;
    }
  f.contact_area_mm2 = f.contact_cells * p.pitch_mm * p.pitch_mm;
  if (f.m00 <= 0) return f;  // no contact: defined zeros
  f.contact = true;
  f.force = f.m00 * p.newton_per_count;
  f.cog_x = f.m10 / f.m00;  // eq. 3
  f.cog_y = f.m01 / f.m00;
  f.cog_x_mm = f.cog_x * p.pitch_mm;
  f.cog_y_mm = f.cog_y * p.pitch_mm;
  const double mu20 = f.m20 / f.m00 - f.cog_x * f.cog_x;
  const double mu02 = f.m02 / f.m00 - f.cog_y * f.cog_y;
  const double mu11 = f.m11 / f.m00 - f.cog_x * f.cog_y;
  f.orientation = 0.5 * std::atan2(2 * mu11, mu20 - mu02);
  const double tr = 0.5 * (mu20 + mu02);
  const double d = std::sqrt(std::max(0.0, 0.25 * (mu20 - mu02) * (mu20 - mu02) + mu11 * mu11));
  const double lmax = tr + d, lmin = std::max(0.0, tr - d);
  f.eccentricity = lmax > 1e-12 ? std::sqrt(std::max(0.0, 1.0 - lmin / lmax)) : 0.0;
  return f;
}

}  // namespace mca::tactile
