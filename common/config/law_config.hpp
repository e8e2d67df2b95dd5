// The one translation from a validated scenario's controller side to the
// control law's configuration. Every driver uses it: hil-sim, hil-firmware,
// and the generator of the MCU images' scenario header. HOST-ONLY (it takes
// the loader's ControllerSide); the result, control::ControlLawConfig, is
// MCU-safe.
#pragma once

#include "common/config/scenario.hpp"
#include "common/control/control_law.hpp"

namespace hil::config {

/// The law for `c` at the given control period [s] (the scenario's rate, or
/// a command-line override already validated by the caller).
[[nodiscard]] inline control::ControlLawConfig LawConfigFor(const ControllerSide& c,
                                                            double period_s) {
  control::ControlLawConfig l;
  l.kind = c.kind;
  l.spsd = c.spsd;
  l.z00 = c.z00;
  l.pd = c.pd;
  l.reference = c.reference;
  l.period_s = period_s;
  l.compensation = c.compensation;
  l.compensation_latency_s = c.compensation_latency_s;
  return l;
}

}  // namespace hil::config
