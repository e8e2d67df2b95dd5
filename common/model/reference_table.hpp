// A reference x_d(t) given as a table of rows (t_i, x_i): a non-owning view
// of arrays held elsewhere (the host's loader reads them from a CSV file,
// common/config/reference_csv.hpp, and keeps them alive with the scenario).
//
//   x_d(t) = linear interpolation of the rows (held at the first row's x
//            before t_0 and at the last row's x after t_{n-1});
//   ẋ_d(t) = linear interpolation of the row velocities v_i: central
//            differences (x_{i+1} − x_{i−1}) / (t_{i+1} − t_{i−1}), v_0 =
//            v_{n−1} = 0 (the table starts and ends at rest); 0 outside;
//   ẍ_d(t) = the slope of that ẋ_d on the row's segment, (v_{i+1} − v_i) /
//            (t_{i+1} − t_i); 0 outside.
// So ẋ_d is continuous and ẍ_d bounded (Assumption 4), a smoothing of the
// linear x_d's own derivative (which jumps at every row); the two differ by
// at most the table's curvature times its spacing.
//
// MCU-safe (no heap; a binary search per evaluation), but only the host
// builds a table: the MCU scenario header refuses shape = "table".
#pragma once

#include <cstdint>

#include "common/model/reference_sample.hpp"

namespace hil::model {

struct ReferenceTableView {
  const double* time_s = nullptr;          ///< t_i [s], strictly increasing
  const double* position_rad = nullptr;    ///< x_i [rad]
  const double* velocity_rad_s = nullptr;  ///< v_i [rad/s] (see above)
  uint32_t rows = 0;                       ///< >= 2 in a loaded table

  /// The segment i with t_i <= t < t_{i+1} (rows >= 2, t_0 <= t < t_{n−1}).
  [[nodiscard]] uint32_t SegmentOf(double t_s) const {
    uint32_t lo = 0, hi = rows - 1;  // t_lo <= t < t_hi
    while (hi - lo > 1) {
      const uint32_t mid = lo + (hi - lo) / 2;
      if (time_s[mid] <= t_s) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return lo;
  }

  /// x_d, ẋ_d, ẍ_d at t [s] (all 0 for an empty view).
  [[nodiscard]] ReferenceSample<double> At(double t_s) const {
    if (rows == 0) return {0.0, 0.0, 0.0};
    if (!(t_s >= time_s[0])) return {position_rad[0], 0.0, 0.0};
    if (rows == 1 || t_s >= time_s[rows - 1]) return {position_rad[rows - 1], 0.0, 0.0};
    const uint32_t i = SegmentOf(t_s);
    const double h = time_s[i + 1] - time_s[i];
    const double s = (t_s - time_s[i]) / h;
    const double v0 = velocity_rad_s[i], v1 = velocity_rad_s[i + 1];
    return {position_rad[i] + s * (position_rad[i + 1] - position_rad[i]), v0 + s * (v1 - v0),
            (v1 - v0) / h};
  }
};

}  // namespace hil::model
