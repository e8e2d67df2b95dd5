// A test case's changes to its scenario, written into the scenario's parsed
// TOML before the scenario loader validates it (test_file.hpp): dotted-key
// overrides and the timed actions mapped onto the scenario's fault schedule
// (Δ segments, [fault.bus] outage / loss share, [fault.sensor] windows).
// Host-only.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/config/toml_reader.hpp"

namespace hil::plant::test {

enum class ActionKind {
  kDelta,        // Δ := delta from at_s (to until_s if given)
  kDeltaClear,   // Δ follows the scenario's schedule again from at_s
  kLinkLoss,     // share of State and Command frames lost over [at_s, until_s)
  kSensorNan,    // no valid position reading over [at_s, until_s)
  kSensorStuck,  // the reading frozen over [at_s, until_s)
  kSensorSpike,  // one reading off by spike_rad at at_s
};
[[nodiscard]] std::vector<std::string> ActionKindNames();

/// `s` split at every `sep` ("a.b" -> {"a", "b"}; "" -> {""}).
[[nodiscard]] std::vector<std::string> SplitAt(const std::string& s, char sep);

struct Action {
  ActionKind kind = ActionKind::kDelta;
  std::string key;  // "action[i]" (errors name it)
  double at_s = 0;
  std::optional<double> until_s;
  double value = 0;   // delta, share or spike_rad
  bool live = false;  // sent as FaultInject frames over the bus instead (delta, link_loss)
};

/// The tools/run-hil --fault-at values ("T:ARGS") of the live actions: each
/// override at at_s, and at until_s the frame that clears every live override.
[[nodiscard]] std::vector<std::string> LiveFaults(const std::vector<Action>& actions);

/// Sets the dotted `key` ("controller.spsd.k_a") of `scenario` to `value`,
/// creating tables on the way; a non-table on the way is the reason returned
/// ("" when set).
[[nodiscard]] std::string SetDotted(toml::table& scenario, const std::string& key,
                                    const toml::node& value);

/// Every override of the test's [overrides] table `o` (a dotted or quoted
/// "a.b" key; an inline table replaces what it names, a plain table merges
/// key by key); the first failure recorded in `errors` under "overrides.KEY".
void ApplyOverrides(toml::table& scenario, const toml::table& o, const config::Table& errors);

/// Reads [[action]] entry `t` (its key "action[i]"); nothing on error.
[[nodiscard]] std::optional<Action> ReadAction(config::Table& t);

/// The actions (but the live ones) written into `scenario` (duration_s: the run's); the first
/// failure recorded in `errors` (the test file's root table) under the
/// action's key.
void ApplyActions(toml::table& scenario, const std::vector<Action>& actions, double duration_s,
                  const config::Table& errors);

}  // namespace hil::plant::test
