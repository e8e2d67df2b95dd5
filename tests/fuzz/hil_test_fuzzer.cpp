// libFuzzer harness: hil-test's test-file reader on arbitrary bytes
// (LoadCaseText: the TOML layer, the overrides and actions written into the
// scenario, the scenario loader, the checks). It must return a value or an
// error, never crash, abort or hang, and what it returns must make sense:
//  - an error names a file and gives a reason;
//  - a loaded case has at least one check, unique check names, every window
//    inside the run, every check evaluable in each of its modes, each of
//    those modes one of the case's; live faults only without sim;
//  - its resolved scenario text loads again as a scenario.
// The case's name sits in tests/fuzz/, so the corpus's scenarios are written
// "../../scenarios/...". HIL_FUZZ_EXPECT=error: a loaded case is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>

#include "common/config/scenario.hpp"
#include "hil_plant/test_runner/test_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

namespace t = hil::plant::test;

const std::string kName = std::string(HIL_SOURCE_DIR) + "/tests/fuzz/fuzz_case.toml";

bool ExpectError() {
  const char* e = std::getenv("HIL_FUZZ_EXPECT");
  return e != nullptr && std::strcmp(e, "error") == 0;
}

void CheckCase(const t::Case& c) {
  HIL_FUZZ_CHECK(!c.checks.empty());
  HIL_FUZZ_CHECK(!c.modes.empty());
  const double duration = c.scenario.controller.run.duration_s;
  std::set<std::string> names;
  for (const t::Check& k : c.checks) {
    HIL_FUZZ_CHECK(names.insert(k.name).second);
    HIL_FUZZ_CHECK(k.t0_s >= 0 && k.t0_s < k.t1_s && k.t1_s <= duration);
    HIL_FUZZ_CHECK(t::Boundless(k.kind) != (k.min.has_value() || k.max.has_value()));
    for (const t::Mode m : k.modes) {
      HIL_FUZZ_CHECK(c.Runs(m));
      HIL_FUZZ_CHECK(t::Evaluable(k.kind, m));
    }
  }
  HIL_FUZZ_CHECK(c.live_faults.empty() || !c.Runs(t::Mode::kSim));
  HIL_FUZZ_CHECK(hil::config::LoadScenarioText(c.scenario_text, c.scenario_file).value.has_value());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto c = t::LoadCaseText(text, kName);
  if (!c) {
    HIL_FUZZ_CHECK(!c.error.file.empty());
    HIL_FUZZ_CHECK(!c.error.reason.empty());
    return 0;
  }
  HIL_FUZZ_CHECK(!ExpectError());
  CheckCase(*c.value);
  return 0;
}
