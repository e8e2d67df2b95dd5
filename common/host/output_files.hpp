// Run outputs written by the host processes (hil-sim, hil-firmware,
// hil-plant): JSON documents (nlohmann-json, keys kept in insertion order so
// that files read top-down as the README describes them) and plain text.
// A file is written to "<path>.tmp" and renamed over <path> only once it is
// complete, so a failed write never leaves a partial file under the final
// name. HOST-ONLY.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "common/bus/can_bus.hpp"
#include "common/error/error.hpp"

namespace hil::host {

using Json = nlohmann::ordered_json;

/// Writes `text` (plus a final newline) to `path`; on failure the error
/// names PATH and the reason.
[[nodiscard]] Status WriteTextFile(const std::string& path, const std::string& text);

/// Writes `json` indented by 2; non-finite numbers are written as null.
[[nodiscard]] Status WriteJsonFile(const std::string& path, const Json& json);

/// Creates `dir` (and parents) if needed; on failure the error names DIR.
[[nodiscard]] Status MakeDirectory(const std::string& dir);

/// A finite double as itself, NaN/inf as JSON null.
[[nodiscard]] inline Json NumberOrNull(double v) {
  return v == v && v - v == 0.0 ? Json(v) : Json(nullptr);
}

/// Adds a transport's counters to `json` as PREFIX + rx, tx,
/// tx_dropped_enobufs, rx_error_frames, rx_overruns.
inline void AddBusStats(Json& json, const bus::BusStats& bs, const std::string& prefix) {
  json[prefix + "rx"] = bs.rx;
  json[prefix + "tx"] = bs.tx;
  json[prefix + "tx_dropped_enobufs"] = bs.tx_dropped_enobufs;
  json[prefix + "rx_error_frames"] = bs.rx_error_frames;
  json[prefix + "rx_overruns"] = bs.rx_overruns;
}

}  // namespace hil::host
