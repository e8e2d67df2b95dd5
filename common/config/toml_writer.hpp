// TOML text from a parsed table, for the loader to read back (the writing
// half of the one TOML layer, toml_reader.hpp): every table inline
// (`key = { ... }`), one `key = value` line per top-level key. Not toml++'s
// formatter: its width estimate casts log10 of a float below 0.1 to size_t
// (undefined behaviour in toml++ 3.3.0). Floats are written in their shortest
// round-trip form, so the loader reads back the same bits. Host-only.
#pragma once

#include <string>

#include "common/config/toml_reader.hpp"

namespace hil::config {

/// The whole table as TOML text.
[[nodiscard]] std::string TomlText(const toml::table& t);

}  // namespace hil::config
