// The desired trajectory at one sampling instant: what a reference gives and
// every controller consumes (Assumption 4: x_d, ẋ_d, ẍ_d bounded).
#pragma once

namespace hil::model {

template <typename S>
struct ReferenceSample {
  S position_rad;          // x_d [rad]
  S velocity_rad_s;        // ẋ_d [rad/s]
  S acceleration_rad_s2;   // ẍ_d [rad/s²]
};

}  // namespace hil::model
