// The design report of a scenario (common/design/design_check.hpp's checks on
// the scenario's plant, controller and reference at a rate and latency), as
// JSON and as text: hil-sim --check, hil-sim's summary, metrics.json's
// "design" block, hil-sweep's table.
#pragma once

#include <string>

#include "common/config/scenario.hpp"
#include "common/design/design_check.hpp"
#include "common/host/output_files.hpp"

namespace hil::plant {

// The design checker's inputs for a scenario at a rate and latency (every
// controller kind: SP-SD gets Proposition 1's conditions, Z00 and PD their
// actuator bound and the sampling check).
[[nodiscard]] control::DesignInputs DesignInputsFor(const config::Scenario& s,
                                                    double control_rate_hz, double latency_s);

[[nodiscard]] host::Json DesignJson(const control::DesignReport& r);
// Human-readable report (several lines), for hil-sim's --check and summary:
// every assumption checked, what a failure does to the guarantee, units on
// every figure. DesignJson holds the same for --check --json and metrics.json.
[[nodiscard]] std::string DesignText(const control::DesignReport& r);

}  // namespace hil::plant
