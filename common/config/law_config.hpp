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
  // Every listed member, by name (ControllerSide has the same members).
  control::ControlLawConfig::Fields(fields::CastVisitor{}, l, c);
  // A table's rows are no listed member: the view goes along (c.reference_table owns them).
  l.reference.table = c.reference.table;
  l.period_s = period_s;
  return l;
}

}  // namespace hil::config
