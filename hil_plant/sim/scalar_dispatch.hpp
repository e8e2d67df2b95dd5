// Runs the closed loop with the controller in the scalar type chosen on the
// command line (host::ScalarKind). One translation unit instantiates the
// loop for all three, so the mains stay quick to compile.
#pragma once

#include <cstdint>
#include <functional>

#include "common/host/scalar_kind.hpp"
#include "hil_plant/sim/closed_loop.hpp"

namespace hil::plant {

/// RunClosedLoop<S> for S = the type of `scalar`; false if the loop failed.
[[nodiscard]] bool RunWithScalar(host::ScalarKind scalar, const config::Scenario& s,
                                 const SimOptions& opt, RunMetrics& metrics, LogSink* log,
                                 const std::function<void(uint64_t, uint64_t)>& progress);

}  // namespace hil::plant
