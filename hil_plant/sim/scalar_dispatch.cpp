#include "hil_plant/sim/scalar_dispatch.hpp"

#include "common/fixed/fixed_scalar_math.hpp"

namespace hil::plant {

bool IsKnownScalar(const std::string& name) {
  return name == "double" || name == "float" || name == "fixed";
}

void RunWithScalar(const std::string& scalar, const config::Scenario& s, const SimOptions& opt,
                   RunMetrics& metrics, RunLog* log,
                   const std::function<void(uint64_t, uint64_t)>& progress) {
  if (scalar == "float") {
    RunClosedLoop<float>(s, opt, metrics, log, progress);
  } else if (scalar == "fixed") {
    RunClosedLoop<fixed::ControlFixed>(s, opt, metrics, log, progress);
  } else {
    RunClosedLoop<double>(s, opt, metrics, log, progress);
  }
}

}  // namespace hil::plant
