// The controller side of the scenario a record was made with, for hil-replay:
// a scenario TOML (config::LoadControllerSide, validated as hil-firmware
// loads it) or a run directory's scenario.json (the scenario as loaded, every
// default filled in: read back by the same field lists that wrote it, each
// number range-checked, [run] checked as the loader checks it). Errors name
// the file, the key and the reason. HOST-ONLY.
#pragma once

#include <string>

#include "common/config/scenario.hpp"

namespace hil::replay {

/// A path ending in ".json" is read as scenario.json, anything else as TOML.
[[nodiscard]] config::Loaded<config::ControllerSide> LoadReplayScenario(const std::string& path);

/// scenario.json's text (`file` names it in errors).
[[nodiscard]] config::Loaded<config::ControllerSide> ControllerSideFromJson(
    const std::string& text, const std::string& file);

}  // namespace hil::replay
