// Runs the closed loop with the controller in the scalar type named at the
// command line: "double", "float" or "fixed".
#pragma once

#include <functional>
#include <string>

#include "hil_plant/sim/closed_loop.hpp"

namespace hil::plant {

[[nodiscard]] bool IsKnownScalar(const std::string& name);

void RunWithScalar(const std::string& scalar, const config::Scenario& s, const SimOptions& opt,
                   RunMetrics& metrics, RunLog* log,
                   const std::function<void(uint64_t, uint64_t)>& progress);

}  // namespace hil::plant
