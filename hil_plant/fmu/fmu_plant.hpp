// An FMI 2.0 co-simulation FMU as the bench's plant ([plant.fmu]): the
// emulator's PlantDynamics, one fmi2DoStep per integration segment (the
// emulator splits each period at Δ switches and command arrivals, as for
// eq. (1)), τ set on the torque input before it, position and velocity read
// back after it. The FMU's failure (a status other than OK/Warning, a
// non-finite output) stops the integration; error() says why. HOST-ONLY.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "common/error/error.hpp"
#include "hil_plant/emulator/plant_emulator.hpp"
#include "hil_plant/fmu/fmu_instance.hpp"

namespace hil::fmu {

class FmuPlant final : public plant::PlantDynamics {
 public:
  /// Loads and initializes the FMU of `spec` at t = 0 (stop time: the run's
  /// duration), its parameters set; errors name the scenario's key, the FMU
  /// and the cause (a missing variable, a wrong causality, a failed call).
  [[nodiscard]] static host::Result<std::unique_ptr<FmuPlant>> Open(
      const config::FmuPlantSpec& spec, double stop_s, LogSink log = {});

  [[nodiscard]] bool Integrate(model::PlantState& state, double tau_Nm, double t_s,
                               double duration_s) override;

  /// The state after initialization (the run's x(0), ẋ(0)).
  [[nodiscard]] model::PlantState InitialState() const override { return initial_; }
  /// Why Integrate failed (empty message while it has not).
  [[nodiscard]] const host::Error& error() const { return error_; }
  [[nodiscard]] uint64_t steps() const { return steps_; }

 private:
  FmuPlant() = default;
  std::unique_ptr<FmuInstance> fmu_;
  fmi2ValueReference torque_ref_ = 0;
  fmi2ValueReference outputs_[2] = {0, 0};
  model::PlantState initial_{};
  host::Error error_;
  uint64_t steps_ = 0;
};

/// The FMU plant of a scenario, or null when it has none (eq. (1)); the error
/// is the scenario's: exit 2 before anything runs.
[[nodiscard]] host::Result<std::unique_ptr<FmuPlant>> OpenScenarioPlant(
    const config::Scenario& scenario, double duration_s, LogSink log = {});

}  // namespace hil::fmu
