// The error every spec reader returns (scenario files, sweep specs, and any
// later format on the TOML layer, toml_reader.hpp): the file, the key, the
// reason. Errors are values: a reader returns Loaded<T>, a value or an error.
// Host-only (std::string).
#pragma once

#include <optional>
#include <string>

namespace hil::config {

struct ConfigError {
  std::string file;
  std::string key;  // dotted path, e.g. "controller.spsd.k1"; empty for syntax errors
  std::string reason;
  [[nodiscard]] std::string Message() const;  // "FILE: KEY: REASON"
};

template <typename T>
struct Loaded {
  std::optional<T> value;
  ConfigError error;
  explicit operator bool() const { return value.has_value(); }
};

}  // namespace hil::config
