// libFuzzer harness: the sweep-spec loader on arbitrary bytes (LoadSpecText,
// what hil-sweep reads), then the expansion of what loaded. It must return a
// value or an error, never crash, abort or hang, and what it returns must
// make sense:
//  - an error names a file and gives a reason;
//  - a loaded spec has one base file per controller, every axis at least one
//    point, runs() = points x controllers within the 1e7-run limit, and every
//    axis value finite;
//  - its expander builds, and its first and last runs are either a
//    validated scenario with the run's values or an error naming the run.
// The spec's name sits in tests/fuzz/, so the corpus's bases are written
// "../../scenarios/...". HIL_FUZZ_EXPECT=error: a loaded spec is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "hil_plant/sweep/sweep_spec.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

namespace sweep = hil::plant::sweep;

const std::string kName = std::string(HIL_SOURCE_DIR) + "/tests/fuzz/fuzz_sweep.toml";

bool ExpectError() {
  const char* e = std::getenv("HIL_FUZZ_EXPECT");
  return e != nullptr && std::strcmp(e, "error") == 0;
}

void CheckError(const hil::config::ConfigError& e) {
  HIL_FUZZ_CHECK(!e.file.empty());
  HIL_FUZZ_CHECK(!e.reason.empty());
  HIL_FUZZ_CHECK(!e.Message().empty());
}

void CheckSpec(const sweep::Spec& s) {
  HIL_FUZZ_CHECK(s.file == kName);
  HIL_FUZZ_CHECK(!s.controllers.empty());
  HIL_FUZZ_CHECK(s.controllers.size() == s.base_files.size());
  HIL_FUZZ_CHECK(!s.metrics.empty());
  uint64_t points = 1;
  for (const sweep::Axis& a : s.axes) {
    HIL_FUZZ_CHECK(a.count >= 1);
    points *= a.count;
  }
  HIL_FUZZ_CHECK(points == s.points);
  HIL_FUZZ_CHECK(s.runs() >= 1 && s.runs() <= 10'000'000);
  for (std::size_t i = 0; i < s.axes.size(); ++i) {
    HIL_FUZZ_CHECK(std::isfinite(sweep::AxisValue(s, i, 0)));
    HIL_FUZZ_CHECK(std::isfinite(sweep::AxisValue(s, i, s.points - 1)));
    HIL_FUZZ_CHECK(!sweep::AxisCell(s, i, 0).empty());
  }
}

void CheckRun(const sweep::Expander& ex, uint64_t index) {
  const auto plan = ex.Plan(index);
  if (!plan) {
    CheckError(plan.error);
    HIL_FUZZ_CHECK(plan.error.file.find("sweep run " + std::to_string(index)) != std::string::npos);
    return;
  }
  HIL_FUZZ_CHECK(plan.value->index == index);
  HIL_FUZZ_CHECK(plan.value->axis_values.size() == ex.spec().axes.size());
  HIL_FUZZ_CHECK(!hil::config::CheckRun(plan.value->scenario.controller.run, kName).has_value());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto spec = sweep::LoadSpecText(text, kName);
  if (!spec) {
    CheckError(spec.error);
    HIL_FUZZ_CHECK(spec.error.file == kName);
    return 0;
  }
  HIL_FUZZ_CHECK(!ExpectError());
  CheckSpec(*spec.value);
  const auto ex = sweep::Expander::Make(*spec.value);
  if (!ex) {
    CheckError(ex.error);
    return 0;
  }
  CheckRun(**ex.value, 0);
  CheckRun(**ex.value, spec.value->runs() - 1);
  return 0;
}
