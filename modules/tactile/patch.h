// The contact patch model shared by the simulated gripper and the DSACON32 simulator: a
// compliant, locally convex contact at (cu, cv) mm from the pad centre whose pressure spread
// grows with the force (sigma = sigma3 * (F / 3 N)^(1/3), Hertz-like) and whose cells sum to
// F / newton_per_count (12-bit counts, clamped).
#pragma once
#include <string>
#include <vector>

#include "mca/data_vector.h"

namespace mca::tactile {

// Data vector elements of `pads` tactile pads, row-major, named f<pad>_<row>_<col> (counts):
// the one naming that the gripper, the driver, the matcher and the heat map share.
std::vector<ElementSpec> pad_cells(int pads, int rows, int cols);

struct PatchModel {
  double pitch_mm = 3.8;
  double sigma3_mm = 2.5;            // spread at 3 N
  double newton_per_count = 0.001;
};

// Fills rows x cols cells (row-major, cell centres symmetric about the pad centre) without noise.
void render_patch(double* cells, int rows, int cols, double cu_mm, double cv_mm, double force_n, const PatchModel& m);

}  // namespace mca::tactile
