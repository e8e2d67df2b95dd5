// What hil-test writes about a run of cases: one console line per check,
// JUnit XML (one testcase per check, the measured value in its message) and
// a self-contained HTML report (per case: the checks table and the run's
// figures as base64 PNGs). Host-only.
#pragma once

#include <string>
#include <vector>

#include "hil_plant/test_runner/checks.hpp"
#include "hil_plant/test_runner/test_file.hpp"

namespace hil::plant::test {

struct CaseResult {
  const Case* test = nullptr;
  bool skipped = false;           // the case does not name the mode
  std::vector<Outcome> outcomes;  // one per check (errors when the run failed)
  double wall_s = 0;              // the case's run and evaluation [s]
  std::string run_dir;            // its run directory
  std::string bundle_dir;         // failed: its reproduction bundle, else ""
  std::vector<std::string> pngs;  // the run's figures
  [[nodiscard]] bool Failed() const;
};

struct Totals {
  std::size_t cases = 0, skipped = 0, checks = 0, failures = 0, errors = 0;
};
[[nodiscard]] Totals Count(const std::vector<CaseResult>& results);

/// One line per check: case, check, measured value, bound, verdict.
[[nodiscard]] std::string ConsoleLines(const CaseResult& r);

/// JUnit XML: <testsuites> with one <testsuite> per case, one <testcase> per check.
[[nodiscard]] std::string JunitXml(const std::vector<CaseResult>& results, const std::string& mode);

/// The HTML report (one file: styles inline, figures as data: URIs).
[[nodiscard]] std::string HtmlReport(const std::vector<CaseResult>& results,
                                     const std::string& mode, const std::string& build_id);

/// `bytes` in base64 (RFC 4648, padded).
[[nodiscard]] std::string Base64(const std::string& bytes);

/// `text` with &, <, >, " and ' escaped for XML and HTML.
[[nodiscard]] std::string Escape(const std::string& text);

}  // namespace hil::plant::test
