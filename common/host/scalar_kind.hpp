// The controller's scalar type, chosen on the command line (--scalar) of
// hil-sim and hil-firmware: double, float, or fixed point (ControlFixed: Q16
// signals, Q32 integrator). One enum, one parser, one dispatcher.
#pragma once

#include <optional>
#include <string>

#include "common/fixed/fixed_scalar_math.hpp"

namespace hil::host {

enum class ScalarKind { kDouble, kFloat, kFixed };

inline constexpr const char* kScalarKindNames[] = {"double", "float", "fixed"};

[[nodiscard]] inline const char* ToString(ScalarKind k) {
  return kScalarKindNames[static_cast<int>(k)];
}

[[nodiscard]] inline std::optional<ScalarKind> ParseScalarKind(const std::string& name) {
  for (int i = 0; i < 3; ++i) {
    if (name == kScalarKindNames[i]) return static_cast<ScalarKind>(i);
  }
  return std::nullopt;
}

template <typename S>
struct ScalarTag {
  using type = S;
};

/// Calls f(ScalarTag<S>{}) with S the C++ type of `kind`; returns its result.
template <typename F>
decltype(auto) WithScalar(ScalarKind kind, F&& f) {
  switch (kind) {
    case ScalarKind::kFloat: return f(ScalarTag<float>{});
    case ScalarKind::kFixed: return f(ScalarTag<fixed::ControlFixed>{});
    case ScalarKind::kDouble: break;
  }
  return f(ScalarTag<double>{});
}

}  // namespace hil::host
