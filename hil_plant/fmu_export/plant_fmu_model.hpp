// The bench's plant as an FMI 2.0 co-simulation model: eq. (1) with its g
// shapes, integrated by the emulator's own RK4 (model::IntegrateSegment), with
// the actuator of eq. (3) in front of it (τ = T·sat(Δ·u/T)) unless the
// parameter `actuator` is false (then τ = u_Nm as given: an importer that
// applies Δ and saturation itself, as the bench does, sets it false).
//
// The variables: inputs u_Nm, delta; outputs x_rad, v_rad_s, tau_Nm,
// saturated; parameters x0_rad, v0_rad_s, max_substep_s, actuator, and one
// per [plant] key of a scenario, taken from model::PlantParams' field list
// (same names, units and ranges as the scenario's keys). One table serves the
// FMU binary (get/set by value reference) and the modelDescription.xml writer,
// so the two cannot disagree. HOST-ONLY (std::string, std::vector).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "common/model/actuator_model.hpp"
#include "common/model/fields.hpp"

namespace hil::fmu_export {

struct PlantFmuState {
  model::PlantParams params{};
  model::PlantState initial{};
  double max_substep_s = 2.5e-4;
  bool actuator = true;
  double u_Nm = 0.0;
  double delta = 1.0;
  model::PlantState state{};
  double tau_Nm = 0.0;
  bool saturated = false;

  /// τ and the saturated flag from the inputs (at a communication point).
  void UpdateOutputs() {
    if (actuator) {
      tau_Nm = model::ActuatorOutput(delta, u_Nm, params.torque_limit_Nm);
      saturated = model::IsSaturated(delta, u_Nm, params.torque_limit_Nm);
    } else {
      tau_Nm = u_Nm;
      saturated = false;
    }
  }
  /// One communication step of h [s] with τ held.
  void Step(double h_s) {
    UpdateOutputs();
    state = model::IntegrateSegment(params, state, tau_Nm, h_s, max_substep_s);
  }
};

enum class VarKind : uint8_t { kReal, kInteger, kBoolean };

struct PlantFmuVariable {
  std::string name;
  uint32_t value_reference;
  const char* causality;    // "input", "output", "parameter"
  const char* variability;  // "continuous", "discrete", "fixed"
  VarKind kind;
  std::string unit;
  std::string description;
  std::size_t offset;       // of the member in PlantFmuState
  uint8_t size;             // of the member: 8 (double), 1 (bool, enum)
  double min = -1e308;      // for Real parameters: the scenario key's range
  double max = 1e308;
  std::vector<int> enum_values;  // for an enum member: the values it may take
};

inline PlantFmuVariable MakeVariable(std::string name, uint32_t vr, const char* causality,
                                     const char* variability, VarKind kind, std::string unit,
                                     std::string description, std::size_t offset, uint8_t size,
                                     double min = -1e308, double max = 1e308) {
  PlantFmuVariable v;
  v.name = std::move(name);
  v.value_reference = vr;
  v.causality = causality;
  v.variability = variability;
  v.kind = kind;
  v.unit = std::move(unit);
  v.description = std::move(description);
  v.offset = offset;
  v.size = size;
  v.min = min;
  v.max = max;
  return v;
}

namespace internal {

template <typename M>
constexpr VarKind KindOf() {
  if constexpr (std::is_same_v<M, bool>) return VarKind::kBoolean;
  if constexpr (std::is_enum_v<M>) return VarKind::kInteger;
  return VarKind::kReal;
}

// "doc (0 none, 1 linear, ...)": the enumerators an Integer parameter takes.
template <typename M>
std::string EnumDoc(const fields::Info& f, std::vector<int>& values) {
  std::string list;
  for (const auto& n : fields::EnumTable<M>::kNames) {
    list += (list.empty() ? "" : ", ") + std::to_string(static_cast<int>(n.value)) + " " + n.key;
    values.push_back(static_cast<int>(n.value));
  }
  return std::string(f.doc) + " (" + list + ")";
}

// Appends one variable per listed member of `s` (nested structs inline).
template <typename T>
void AddFields(std::vector<PlantFmuVariable>& out, const PlantFmuState& base, const T& s,
               uint32_t& next_vr) {
  T::Fields(
      [&](const fields::Info& f, const auto& m) {
        using M = std::remove_cv_t<std::remove_reference_t<decltype(m)>>;
        if constexpr (fields::kHasFields<M>) {
          AddFields(out, base, m, next_vr);
        } else {
          PlantFmuVariable v = MakeVariable(
              f.key, next_vr++, "parameter", "fixed", KindOf<M>(), f.unit, f.doc,
              static_cast<std::size_t>(reinterpret_cast<const char*>(&m) -
                                       reinterpret_cast<const char*>(&base)),
              static_cast<uint8_t>(sizeof(M)));
          if constexpr (std::is_enum_v<M>) v.description = EnumDoc<M>(f, v.enum_values);
          if constexpr (!std::is_enum_v<M>) {
            v.min = f.range.lo > -1e308 ? f.range.lo : -1e308;
            v.max = f.range.hi < 1e308 ? f.range.hi : 1e308;
          }
          out.push_back(std::move(v));
        }
      },
      s);
}

}  // namespace internal

/// The variable table, value references 0.. in order.
inline std::vector<PlantFmuVariable> PlantFmuVariables() {
  static const PlantFmuState base{};
  const auto at = [](const auto& member) {
    return static_cast<std::size_t>(reinterpret_cast<const char*>(&member) -
                                    reinterpret_cast<const char*>(&base));
  };
  std::vector<PlantFmuVariable> v = {
      MakeVariable("u_Nm", 0, "input", "continuous", VarKind::kReal, "N.m", "actuator command u", at(base.u_Nm), 8),
      MakeVariable("delta", 1, "input", "continuous", VarKind::kReal, "", "loss of effectiveness Δ (1: healthy)",
       at(base.delta), 8),
      MakeVariable("x_rad", 2, "output", "continuous", VarKind::kReal, "rad", "position x",
       at(base.state.position_rad), 8),
      MakeVariable("v_rad_s", 3, "output", "continuous", VarKind::kReal, "rad/s", "velocity dx/dt",
       at(base.state.velocity_rad_s), 8),
      MakeVariable("tau_Nm", 4, "output", "continuous", VarKind::kReal, "N.m",
       "actuator output τ = T·sat(Δ·u/T) (u_Nm when actuator is false)", at(base.tau_Nm), 8),
      MakeVariable("saturated", 5, "output", "discrete", VarKind::kBoolean, "", "|Δ·u| ≥ T",
       at(base.saturated), 1),
      MakeVariable("x0_rad", 6, "parameter", "fixed", VarKind::kReal, "rad", "initial position",
       at(base.initial.position_rad), 8),
      MakeVariable("v0_rad_s", 7, "parameter", "fixed", VarKind::kReal, "rad/s", "initial velocity",
       at(base.initial.velocity_rad_s), 8),
      MakeVariable("max_substep_s", 8, "parameter", "fixed", VarKind::kReal, "s",
       "longest RK4 step within a communication step", at(base.max_substep_s), 8, 1e-9, 1.0),
      MakeVariable("actuator", 9, "parameter", "fixed", VarKind::kBoolean, "",
       "true: τ = T·sat(Δ·u/T) inside the FMU; false: τ = u_Nm", at(base.actuator), 1),
  };
  uint32_t next_vr = 10;
  internal::AddFields(v, base, base.params, next_vr);
  return v;
}

}  // namespace hil::fmu_export
