// The rows of a [reference] shape = "table": a CSV file of (t [s], x_d [rad])
// read and validated when the scenario is loaded, and the arrays the
// trajectory's view (model::ReferenceTableView) points into. Host-only
// (std::vector, file I/O); the MCU header refuses the table.
//
// Format (a regular file: a FIFO would block the loader): one row per line,
// "t_s,x_d_rad" (two finite numbers, comma separated, spaces allowed); blank
// lines and lines starting with '#' are skipped; the first other line may be
// the header "t_s,x_d_rad". Rules: at
// least 2 rows, at most kMaxReferenceRows; t >= 0 and strictly increasing,
// each step at most the given spacing (a coarser table's velocity jumps from
// row to row); |x_d| within the given bound. Errors name the CSV's line.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/model/reference_table.hpp"

namespace hil::config {

inline constexpr std::size_t kMaxReferenceRows = 1000000;
inline constexpr double kMinReferenceRowStepS = 1e-6;  // [s] smallest step between rows

struct ReferenceTableData {
  std::string file;                    // the CSV (the loader: its absolute path)
  std::vector<double> time_s;          // t_i [s]
  std::vector<double> position_rad;    // x_i [rad]
  std::vector<double> velocity_rad_s;  // v_i [rad/s]: central differences, 0 at both ends

  /// The view the trajectory holds (valid while this lives, unchanged).
  [[nodiscard]] model::ReferenceTableView View() const {
    return {time_s.data(), position_rad.data(), velocity_rad_s.data(),
            static_cast<uint32_t>(time_s.size())};
  }
};

/// The rows of `text` (the file `file`, for messages); nullopt on success,
/// else "FILE:LINE: reason" (or "FILE: reason" for the whole table).
[[nodiscard]] std::optional<std::string> ParseReferenceCsv(const std::string& text,
                                                           const std::string& file,
                                                           double max_step_s, double max_abs_rad,
                                                           ReferenceTableData* out);

/// The same on the file at `path` (unreadable: "FILE: reason").
[[nodiscard]] std::optional<std::string> ReadReferenceCsv(const std::string& path,
                                                          double max_step_s, double max_abs_rad,
                                                          ReferenceTableData* out);

}  // namespace hil::config
