#include "tactile/patch.h"

#include <algorithm>
#include <cmath>

namespace mca::tactile {

std::vector<ElementSpec> pad_cells(int pads, int rows, int cols) {
  std::vector<ElementSpec> e;
  e.reserve(size_t(pads * rows * cols));
  for (int f = 0; f < pads; ++f)
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        e.push_back({"f" + std::to_string(f) + "_" + std::to_string(r) + "_" + std::to_string(c), "counts", 0, ""});
  return e;
}

void render_patch(double* cells, int rows, int cols, double cu, double cv, double F, const PatchModel& m) {
  const double sigma = m.sigma3_mm * std::cbrt(std::max(F, 1e-6) / 3.0);
  const double total = F / m.newton_per_count;
  const double area = m.pitch_mm * m.pitch_mm;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      double v = 0;
      if (F > 0) {
        const double x = (c - (cols - 1) / 2.0) * m.pitch_mm, y = (r - (rows - 1) / 2.0) * m.pitch_mm;
        const double d2 = (x - cu) * (x - cu) + (y - cv) * (y - cv);
        v = total * area / (2 * M_PI * sigma * sigma) * std::exp(-0.5 * d2 / (sigma * sigma));
      }
      cells[r * cols + c] = v;
    }
}

}  // namespace mca::tactile
