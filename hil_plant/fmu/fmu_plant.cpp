#include "hil_plant/fmu/fmu_plant.hpp"

#include <cmath>
#include <cstdio>
#include <type_traits>

#include "common/model/fields.hpp"

namespace hil::fmu {
namespace {

using OpenResult = host::Result<std::unique_ptr<FmuPlant>>;

// A Real variable of one of the causalities, or the error (key: the scenario's).
host::Result<const Variable*> RealVariable(const FmuInstance& fmu, const std::string& name,
                                           const std::vector<Causality>& allowed,
                                           const std::string& key) {
  auto v = fmu.Require(name, allowed);
  if (!v) return host::Result<const Variable*>::Fail({fmu.path(), key, name + ": " + v.error.reason});
  if ((*v.value)->type != VarType::kReal) {
    return host::Result<const Variable*>::Fail(
        {fmu.path(), key, name + ": a " + ToString((*v.value)->type) + " variable, not Real"});
  }
  return v;
}

}  // namespace

OpenResult FmuPlant::Open(const config::FmuPlantSpec& spec, double stop_s, LogSink log) {
  auto loaded = FmuInstance::Load(spec.path, "hil_plant", std::move(log));
  if (!loaded) return OpenResult::Fail(loaded.error);
  std::unique_ptr<FmuPlant> p(new FmuPlant());
  p->fmu_ = std::move(*loaded.value);
  const auto torque = RealVariable(*p->fmu_, spec.torque_input, {Causality::kInput},
                                   "plant.fmu.torque_input");
  if (!torque) return OpenResult::Fail(torque.error);
  const std::vector<Causality> outputs = {Causality::kOutput, Causality::kLocal};
  const auto x = RealVariable(*p->fmu_, spec.position_output, outputs, "plant.fmu.position_output");
  if (!x) return OpenResult::Fail(x.error);
  const auto v = RealVariable(*p->fmu_, spec.velocity_output, outputs, "plant.fmu.velocity_output");
  if (!v) return OpenResult::Fail(v.error);
  std::vector<StartValue> starts;
  for (const auto& [name, value] : spec.parameters) {
    auto param = p->fmu_->Require(name, {Causality::kParameter, Causality::kInput});
    if (!param) return OpenResult::Fail({spec.path, "plant.fmu.parameters." + name, param.error.reason});
    starts.push_back({name, value});
  }
  if (auto s = p->fmu_->Initialize(0.0, stop_s, starts); !s) return OpenResult::Fail(s.error());
  p->torque_ref_ = (*torque.value)->value_reference;
  p->outputs_[0] = (*x.value)->value_reference;
  p->outputs_[1] = (*v.value)->value_reference;
  double state[2] = {0, 0};
  if (auto s = p->fmu_->GetReals(p->outputs_, state, 2); !s) return OpenResult::Fail(s.error());
  if (!std::isfinite(state[0]) || !std::isfinite(state[1])) {
    return OpenResult::Fail({spec.path, "", "the initial position or velocity is not finite"});
  }
  p->initial_ = {state[0], state[1]};
  return OpenResult::Ok(std::move(p));
}

bool FmuPlant::Integrate(model::PlantState& state, double tau_Nm, double t_s,
                         double duration_s) {
  host::Status s = fmu_->SetReals(&torque_ref_, &tau_Nm, 1);
  if (s) s = fmu_->DoStep(t_s, duration_s);
  double out[2] = {0, 0};
  if (s) s = fmu_->GetReals(outputs_, out, 2);
  if (s && !(std::isfinite(out[0]) && std::isfinite(out[1]))) {
    char what[96];
    std::snprintf(what, sizeof what, "the position or velocity is not finite after t = %.9g s",
                  t_s + duration_s);
    s = host::Status::Fail(fmu_->path(), what);
  }
  if (!s) {
    error_ = s.error();
    return false;
  }
  ++steps_;
  state = {out[0], out[1]};
  return true;
}

namespace {

// [plant]'s keys by name, as FMU parameters (enums by their value).
template <typename T>
void AppendPlantKeys(const T& s, std::vector<std::pair<std::string, double>>& out) {
  T::Fields(
      [&out](const fields::Info& f, const auto& m) {
        using M = std::remove_cv_t<std::remove_reference_t<decltype(m)>>;
        if constexpr (fields::kHasFields<M>) {
          AppendPlantKeys(m, out);
        } else {
          out.emplace_back(f.key, static_cast<double>(m));
        }
      },
      s);
}

}  // namespace

OpenResult OpenScenarioPlant(const config::Scenario& scenario, double duration_s, LogSink log) {
  if (!scenario.plant.fmu.enabled()) return OpenResult::Ok(nullptr);
  config::FmuPlantSpec spec = scenario.plant.fmu;
  if (spec.plant_parameters) {
    std::vector<std::pair<std::string, double>> params;
    AppendPlantKeys(scenario.plant.params, params);
    params.emplace_back("x0_rad", scenario.plant.initial.position_rad);
    params.emplace_back("v0_rad_s", scenario.plant.initial.velocity_rad_s);
    params.emplace_back("max_substep_s", scenario.controller.run.max_substep_s);
    params.insert(params.end(), spec.parameters.begin(), spec.parameters.end());
    spec.parameters = std::move(params);
  }
  auto p = FmuPlant::Open(spec, duration_s, std::move(log));
  if (!p) {
    host::Error e = p.error;
    e.file = scenario.file + " [plant.fmu] " + e.file;
    return OpenResult::Fail(e);
  }
  return p;
}

}  // namespace hil::fmu
