// The plant FMU's start values: the scenario the build compiled in
// (sil_scenario.hpp from hil_scenario_header(); HIL_FMU_GUID from CMake, a
// hash of that scenario and the variable table's source).
#pragma once

#include "hil_plant/fmu_export/plant_fmu_model.hpp"
#include "sil_scenario.hpp"

namespace hil::fmu_export {

inline constexpr const char* kGuid = HIL_FMU_GUID;
inline constexpr const char* kModelIdentifier = "hil_plant";

inline PlantFmuState DefaultState() {
  const plant::PlantEmulatorConfig c =
      sil_scenario::MakePlantConfig(1.0 / sil_scenario::kControlRateHz);
  PlantFmuState s;
  s.params = c.params;
  s.initial = c.initial;
  s.state = c.initial;
  s.max_substep_s = c.max_substep_s;
  s.UpdateOutputs();
  return s;
}

}  // namespace hil::fmu_export
