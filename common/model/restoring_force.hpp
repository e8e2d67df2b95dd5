// Restoring-force shape g(x) of eq. (1): the plant applies α·g(x); the SP-SD
// regressor carries g(x) as its 4th entry (the shape is known to the
// controller, the magnitude α is not).
#pragma once

#include <cstdint>

#include "common/math/scalar_math.hpp"
#include "common/model/fields.hpp"

namespace hil::model {

enum class RestoringShape : uint8_t {
  kNone = 0,        // g(x) = 0 (Example 1: gearbox, friction only)
  kLinear = 1,      // g(x) = x (pneumatic muscle); unbounded, breaks Assumption 1
  kSine = 2,        // g(x) = sin(x) (pendulum, Example 2)
  kSaturating = 3,  // g(x) = tanh(x / x_scale) (magnetic actuator)
};

}  // namespace hil::model

template <>
struct hil::fields::EnumTable<hil::model::RestoringShape> {
  static constexpr const char* kType = "model::RestoringShape";
  static constexpr EnumName<model::RestoringShape> kNames[] = {
      {model::RestoringShape::kNone, "none", "kNone"},
      {model::RestoringShape::kLinear, "linear", "kLinear"},
      {model::RestoringShape::kSine, "sin", "kSine"},
      {model::RestoringShape::kSaturating, "saturating", "kSaturating"},
  };
};

namespace hil::model {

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

  // Keys of the enclosing table ([controller], [plant]): restoring, restoring_scale_rad.
  template <typename V, typename... Self>
  static constexpr void Fields(V&& v, Self&... s) {
    v(fields::Optional("shape", "", fields::Range::Any(),
                       "g(x): none, linear (x), sin (sin x), saturating (tanh(x / x_scale))")
          .Key("restoring"),
      s.shape...);
    v(fields::Required("x_scale_rad", "rad", fields::Range::Positive(),
                       "x_scale of the saturating g")
          .Key("restoring_scale_rad")
          .When(fields::KeyOf(RestoringShape::kSaturating)),
      s.x_scale_rad...);
  }

  template <typename To>
  [[nodiscard]] RestoringForce<To> Cast() const {
    return fields::CastFields<RestoringForce<To>>(*this);
  }
};

[[nodiscard]] inline const char* ToString(RestoringShape s) { return fields::KeyOf(s); }

}  // namespace hil::model
