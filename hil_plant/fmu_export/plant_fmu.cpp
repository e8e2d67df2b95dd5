// The FMI 2.0 co-simulation functions of the bench's plant FMU (shared library
// binaries/linux64/hil_plant.so): PlantFmuState behind the standard's C API.
// Defaults (every parameter's start value) are the scenario the build compiled
// in (hil_scenario_header(): sil_scenario.hpp), the same values as the
// modelDescription.xml that plant_fmu_describe.cpp writes from them.
//
// Phases as the standard's state machine: instantiated → initialization mode →
// stepping → terminated; a call in the wrong phase, an unknown value
// reference, a non-finite value or one outside a parameter's range is
// fmi2Error (logged through the importer's logger); after fmi2Error only
// fmi2FreeInstance and fmi2Reset are accepted.
#include <cmath>
#include <cstring>
#include <new>
#include <string>

#include "hil_plant/fmu/fmi2_api.h"
#include "hil_plant/fmu_export/plant_fmu_defaults.hpp"
#include "hil_plant/fmu_export/plant_fmu_model.hpp"

#define HIL_FMU_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

using hil::fmu_export::PlantFmuState;
using hil::fmu_export::PlantFmuVariable;
using hil::fmu_export::VarKind;

enum class Phase { kInstantiated, kInitialization, kStepping, kTerminated, kError };

struct Instance {
  std::string name;
  fmi2CallbackFunctions callbacks{};
  PlantFmuState s = hil::fmu_export::DefaultState();
  std::vector<PlantFmuVariable> variables = hil::fmu_export::PlantFmuVariables();
  Phase phase = Phase::kInstantiated;
  double time_s = 0.0;
};

fmi2Status Fail(Instance* inst, const std::string& message) {
  if (inst == nullptr) return fmi2Error;
  inst->phase = Phase::kError;
  if (inst->callbacks.logger != nullptr) {
    inst->callbacks.logger(inst->callbacks.componentEnvironment, inst->name.c_str(), fmi2Error,
                           "logStatusError", "%s", message.c_str());
  }
  return fmi2Error;
}

Instance* Of(fmi2Component c) { return static_cast<Instance*>(c); }

const PlantFmuVariable* Find(Instance* inst, fmi2ValueReference vr) {
  return vr < inst->variables.size() ? &inst->variables[vr] : nullptr;
}

char* Address(Instance* inst, const PlantFmuVariable& v) {
  return reinterpret_cast<char*>(&inst->s) + v.offset;
}

// A value for variable v, or the reason it cannot be set now.
std::string SetValue(Instance* inst, const PlantFmuVariable& v, double value) {
  const bool parameter = std::strcmp(v.causality, "parameter") == 0;
  const bool input = std::strcmp(v.causality, "input") == 0;
  if (!parameter && !input) return v.name + " is an output: it cannot be set";
  if (parameter && inst->phase != Phase::kInstantiated && inst->phase != Phase::kInitialization) {
    return v.name + " is a fixed parameter: set it before fmi2ExitInitializationMode";
  }
  if (!std::isfinite(value)) return v.name + ": not a finite value";
  if (v.kind == VarKind::kReal) {
    if (value < v.min || value > v.max) return v.name + ": outside its range";
    std::memcpy(Address(inst, v), &value, sizeof value);
    return {};
  }
  if (v.kind == VarKind::kBoolean) {
    *reinterpret_cast<bool*>(Address(inst, v)) = value != 0.0;
    return {};
  }
  const int i = static_cast<int>(value);
  bool allowed = false;
  for (int e : v.enum_values) allowed = allowed || e == i;
  if (!allowed) return v.name + ": " + std::to_string(i) + " is not one of its values";
  *reinterpret_cast<uint8_t*>(Address(inst, v)) = static_cast<uint8_t>(i);
  return {};
}

double GetValue(Instance* inst, const PlantFmuVariable& v) {
  const char* p = Address(inst, v);
  if (v.kind == VarKind::kReal) {
    double d;
    std::memcpy(&d, p, sizeof d);
    return d;
  }
  if (v.kind == VarKind::kBoolean) return *reinterpret_cast<const bool*>(p) ? 1.0 : 0.0;
  return *reinterpret_cast<const uint8_t*>(p);
}

template <typename T>
fmi2Status SetMany(fmi2Component c, const fmi2ValueReference vr[], size_t n, const T value[],
                   VarKind kind) {
  Instance* inst = Of(c);
  if (inst == nullptr || inst->phase == Phase::kError) return fmi2Error;
  for (size_t i = 0; i < n; ++i) {
    const PlantFmuVariable* v = Find(inst, vr[i]);
    if (v == nullptr || v->kind != kind) {
      return Fail(inst, "value reference " + std::to_string(vr[i]) + ": no variable of this type");
    }
    if (std::string why = SetValue(inst, *v, static_cast<double>(value[i])); !why.empty()) {
      return Fail(inst, why);
    }
  }
  return fmi2OK;
}

template <typename T>
fmi2Status GetMany(fmi2Component c, const fmi2ValueReference vr[], size_t n, T value[],
                   VarKind kind) {
  Instance* inst = Of(c);
  if (inst == nullptr || inst->phase == Phase::kError) return fmi2Error;
  if (inst->phase == Phase::kInstantiated || inst->phase == Phase::kInitialization) {
    inst->s.UpdateOutputs();
  }
  for (size_t i = 0; i < n; ++i) {
    const PlantFmuVariable* v = Find(inst, vr[i]);
    if (v == nullptr || v->kind != kind) {
      return Fail(inst, "value reference " + std::to_string(vr[i]) + ": no variable of this type");
    }
    value[i] = static_cast<T>(GetValue(inst, *v));
  }
  return fmi2OK;
}

}  // namespace

HIL_FMU_EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
HIL_FMU_EXPORT const char* fmi2GetVersion(void) { return "2.0"; }

HIL_FMU_EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                             fmi2String /*resources*/,
                                             const fmi2CallbackFunctions* functions,
                                             fmi2Boolean /*visible*/, fmi2Boolean /*logging*/) {
  const bool good_guid = guid != nullptr && std::strcmp(guid, hil::fmu_export::kGuid) == 0;
  if (functions != nullptr && functions->logger != nullptr && (!good_guid || type != fmi2CoSimulation)) {
    functions->logger(functions->componentEnvironment, name ? name : "", fmi2Error, "logStatusError",
                      "%s", !good_guid ? "the GUID is not this FMU's" : "co-simulation only");
  }
  if (!good_guid || type != fmi2CoSimulation) return nullptr;
  auto* inst = new (std::nothrow) Instance();
  if (inst == nullptr) return nullptr;
  inst->name = name ? name : "";
  if (functions != nullptr) inst->callbacks = *functions;
  return inst;
}

HIL_FMU_EXPORT void fmi2FreeInstance(fmi2Component c) { delete Of(c); }

HIL_FMU_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean, size_t,
                                              const fmi2String[]) {
  return c ? fmi2OK : fmi2Error;
}

HIL_FMU_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real,
                                              fmi2Real start_s, fmi2Boolean, fmi2Real) {
  Instance* inst = Of(c);
  if (inst == nullptr || inst->phase != Phase::kInstantiated) return Fail(inst, "fmi2SetupExperiment: not after fmi2Instantiate");
  if (!std::isfinite(start_s)) return Fail(inst, "fmi2SetupExperiment: start time not finite");
  inst->time_s = start_s;
  return fmi2OK;
}

HIL_FMU_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  Instance* inst = Of(c);
  if (inst == nullptr || inst->phase != Phase::kInstantiated) return Fail(inst, "fmi2EnterInitializationMode: wrong phase");
  inst->phase = Phase::kInitialization;
  return fmi2OK;
}

HIL_FMU_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  Instance* inst = Of(c);
  if (inst == nullptr || inst->phase != Phase::kInitialization) return Fail(inst, "fmi2ExitInitializationMode: wrong phase");
  inst->s.state = inst->s.initial;
  inst->s.UpdateOutputs();
  inst->phase = Phase::kStepping;
  return fmi2OK;
}

HIL_FMU_EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
  Instance* inst = Of(c);
  if (inst == nullptr || inst->phase != Phase::kStepping) return Fail(inst, "fmi2Terminate: wrong phase");
  inst->phase = Phase::kTerminated;
  return fmi2OK;
}

HIL_FMU_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  Instance* inst = Of(c);
  if (inst == nullptr) return fmi2Error;
  inst->s = hil::fmu_export::DefaultState();
  inst->phase = Phase::kInstantiated;
  return fmi2OK;
}

HIL_FMU_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      const fmi2Real v[]) {
  return SetMany(c, vr, n, v, VarKind::kReal);
}
HIL_FMU_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                         const fmi2Integer v[]) {
  return SetMany(c, vr, n, v, VarKind::kInteger);
}
HIL_FMU_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                         const fmi2Boolean v[]) {
  return SetMany(c, vr, n, v, VarKind::kBoolean);
}
HIL_FMU_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Real v[]) {
  return GetMany(c, vr, n, v, VarKind::kReal);
}
HIL_FMU_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                         fmi2Integer v[]) {
  return GetMany(c, vr, n, v, VarKind::kInteger);
}
HIL_FMU_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                         fmi2Boolean v[]) {
  return GetMany(c, vr, n, v, VarKind::kBoolean);
}

HIL_FMU_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t_s, fmi2Real h_s, fmi2Boolean) {
  Instance* inst = Of(c);
  if (inst == nullptr || inst->phase != Phase::kStepping) return Fail(inst, "fmi2DoStep: not in the stepping phase");
  if (!(h_s > 0.0) || !std::isfinite(h_s) || !std::isfinite(t_s)) {
    return Fail(inst, "fmi2DoStep: the step size must be positive and finite");
  }
  inst->s.Step(h_s);
  inst->s.UpdateOutputs();
  inst->time_s = t_s + h_s;
  if (!std::isfinite(inst->s.state.position_rad) || !std::isfinite(inst->s.state.velocity_rad_s)) {
    return Fail(inst, "the state is no longer finite (a parameter out of its physical range?)");
  }
  return fmi2OK;
}
