// Tactile features of one sensor matrix (paper section 2.2, eqs. 2-3): image moments up to
// the 2nd order,
//   m_pq = sum_x sum_y f(x, y) x^p y^q          (eq. 2; the paper prints y^p, a typo)
// the force from m_00 through a calibration factor, the centre of gravity
//   x_c = m_10 / m_00,  y_c = m_01 / m_00       (eq. 3)
// and, from the central moments mu_20, mu_02, mu_11 (normalised by m_00):
//   orientation  theta = 0.5 atan2(2 mu_11, mu_20 - mu_02)   (major axis from the x axis)
//   eccentricity e = sqrt(1 - lambda_min / lambda_max), lambda the eigenvalues of
//                [[mu_20, mu_11], [mu_11, mu_02]]  (0 for a round patch, towards 1 for a line)
// and the contact area: cells above a threshold, times the cell area. Coordinates are cell
// indices (x = column, y = row, cell centres at integers) and millimetres (x_mm = x * pitch).
// Zero contact gives found = false and zeros, never NaN. Nothing allocates.
#pragma once
#include <cstddef>

namespace mca::tactile {

struct TactileFeatures {
  bool contact = false;
  double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m02 = 0, m11 = 0;
  double force = 0;                  // N
  double cog_x = 0, cog_y = 0;       // cells
  double cog_x_mm = 0, cog_y_mm = 0; // mm
  double orientation = 0;            // rad
  double eccentricity = 0;
  int contact_cells = 0;
  double contact_area_mm2 = 0;
  double peak = 0;                   // largest cell value
};

struct TactileParams {
  double newton_per_count = 0.001;  // calibration factor: force = m00 * factor
  double threshold = 50;            // counts: a cell is in contact above this
  double pitch_mm = 3.8;
};

// `cells` is row-major, rows x cols. Cells at or below the threshold do not contribute to
// the moments either (sensor noise floor).
TactileFeatures compute_features(const double* cells, int rows, int cols, const TactileParams& p);

}  // namespace mca::tactile
