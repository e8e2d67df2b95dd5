// The error every spec reader returns (scenario files, sweep specs, and any
// later format on the TOML layer, toml_reader.hpp): the file, the key, the
// reason. It is the host's one error type (common/error/error.hpp) with the
// key a dotted path. Errors are values: a reader returns Loaded<T>, a value
// or an error. Host-only (std::string).
#pragma once

#include <string>

#include "common/error/error.hpp"

namespace hil::config {

// host::Error whose key is a dotted path, e.g. "controller.spsd.k1" (empty
// for syntax errors).
struct ConfigError : host::Error {
  [[nodiscard]] std::string Message() const;  // "FILE: KEY: REASON"
};

template <typename T>
using Loaded = host::Result<T, ConfigError>;

}  // namespace hil::config
