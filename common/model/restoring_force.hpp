// Restoring-force shape g(x) of eq. (1): the plant applies α·g(x); the SP-SD
// regressor carries g(x) as its 4th entry (the shape is known to the
// controller, the magnitude α is not).
#pragma once

#include <cstdint>

#include "common/math/scalar_math.hpp"

namespace hil::model {

enum class RestoringShape : uint8_t {
  kNone = 0,        // g(x) = 0 (Example 1: gearbox, friction only)
  kLinear = 1,      // g(x) = x (pneumatic muscle); unbounded, breaks Assumption 1
  kSine = 2,        // g(x) = sin(x) (pendulum, Example 2)
  kSaturating = 3,  // g(x) = tanh(x / x_scale) (magnetic actuator)
};

template <typename S>
struct RestoringForce {
  RestoringShape shape = RestoringShape::kNone;
  S x_scale_rad = math::FromDouble<S>(1.0);  // only for kSaturating, > 0

  // Inline: the SP-SD regressor calls it every period (a call at -Os on the MCU).
  [[nodiscard, gnu::always_inline]] S operator()(S x_rad) const {
    switch (shape) {
      case RestoringShape::kLinear:
        return x_rad;
      case RestoringShape::kSine:
        return math::Sin(x_rad);
      case RestoringShape::kSaturating:
        return math::Tanh(x_rad / x_scale_rad);
      case RestoringShape::kNone:
      default:
        return math::FromDouble<S>(0.0);
    }
  }

  // sup |g(x)| over all x, or a negative value when g is unbounded.
  [[nodiscard]] double Bound() const {
    switch (shape) {
      case RestoringShape::kLinear:
        return -1.0;
      case RestoringShape::kSine:
      case RestoringShape::kSaturating:
        return 1.0;
      case RestoringShape::kNone:
      default:
        return 0.0;
    }
  }

  template <typename To>
  [[nodiscard]] RestoringForce<To> Cast() const {
    return RestoringForce<To>{shape, math::FromDouble<To>(math::ToDouble(x_scale_rad))};
  }
};

[[nodiscard]] inline const char* ToString(RestoringShape s) {
  switch (s) {
    case RestoringShape::kNone: return "none";
    case RestoringShape::kLinear: return "linear";
    case RestoringShape::kSine: return "sin";
    case RestoringShape::kSaturating: return "saturating";
  }
  return "?";
}

}  // namespace hil::model
