// libFuzzer harness: the scenario loader on arbitrary bytes. Both loaders
// (LoadScenario, what the plant and hil-sim read; LoadControllerSide, what
// the firmware reads) must return a value or an error, never crash, abort or
// hang, and what they return must make sense:
//  - an error names the file and gives a reason;
//  - a loaded scenario passes the checks the programs run on it (CheckRun,
//    CheckIntegration: the loader validated it, so a program given no flag
//    never refuses it) and its values are finite where a run uses them;
//  - the controller side of a loaded scenario loads by itself too, with the
//    same [run] (the firmware and the plant agree on the run).
// HIL_FUZZ_EXPECT=error (the replay of tests/data/toml_unreachable.toml):
// a loaded value is a finding.
// The shield alone (config::Shield, docs/toml.md) must keep toml++ from its
// unreachable branch: valid UTF-8 without control characters (what toml++
// itself checks before classifying) is also parsed shielded with the
// guard's lexer bypassed, so UBSan reports any code point the shield misses.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "common/config/scenario.hpp"
#include "common/config/toml_guard.hpp"
#include "common/config/toml_reader.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

constexpr const char* kName = "fuzz.toml";

bool ExpectError() {
  static const bool expect = [] {
    const char* e = std::getenv("HIL_FUZZ_EXPECT");
    return e != nullptr && std::strcmp(e, "error") == 0;
  }();
  return expect;
}

void CheckError(const hil::config::ConfigError& e) {
  HIL_FUZZ_CHECK(e.file == kName);
  HIL_FUZZ_CHECK(!e.reason.empty());
  HIL_FUZZ_CHECK(!e.Message().empty());
}

void CheckRunUsable(const hil::config::RunSettings& run) {
  HIL_FUZZ_CHECK(!hil::config::CheckRun(run, kName).has_value());
  HIL_FUZZ_CHECK(std::isfinite(run.duration_s) && std::isfinite(run.control_rate_hz));
  HIL_FUZZ_CHECK(std::isfinite(run.period_s()) && run.period_s() > 0.0);
  HIL_FUZZ_CHECK(run.node_id >= 0 && run.node_id <= 15);
}

// Valid UTF-8 (no overlong form, surrogate or code point past U+10FFFF)
// with no control character but tab, LF and CR.
bool PlainUtf8(const std::string& text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  for (std::size_t i = 0; i < text.size();) {
    const unsigned c = p[i];
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) return false;
      ++i;
      continue;
    }
    const std::size_t len = (c & 0xE0) == 0xC0   ? 2
                            : (c & 0xF0) == 0xE0 ? 3
                            : (c & 0xF8) == 0xF0 ? 4
                                                 : 0;
    if (len == 0 || i + len > text.size()) return false;
    uint32_t cp = c & (len == 2 ? 0x1F : len == 3 ? 0x0F : 0x07);
    for (std::size_t j = 1; j < len; ++j) {
      if ((p[i + j] & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (p[i + j] & 0x3F);
    }
    const uint32_t min_cp = len == 2 ? 0x80 : len == 3 ? 0x800 : 0x10000;
    if (cp < min_cp || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += len;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto scenario = hil::config::LoadScenarioText(text, kName);
  const auto controller = hil::config::LoadControllerSideText(text, kName);
  if (!scenario) CheckError(scenario.error);
  if (!controller) CheckError(controller.error);
  if (ExpectError()) HIL_FUZZ_CHECK(!scenario && !controller);
  if (scenario) {
    const hil::config::Scenario& s = *scenario.value;
    CheckRunUsable(s.controller.run);
    HIL_FUZZ_CHECK(!hil::config::CheckIntegration(s.plant.params, s.controller.run, kName));
    HIL_FUZZ_CHECK(s.plant.params.inertia_kg_m2 > 0.0 &&
                   std::isfinite(s.plant.params.inertia_kg_m2));
    HIL_FUZZ_CHECK(std::isfinite(s.plant.params.torque_limit_Nm));
    // The firmware reads the same file: it must load its side, the same run.
    HIL_FUZZ_CHECK(static_cast<bool>(controller));
    HIL_FUZZ_CHECK(controller.value->run.duration_s == s.controller.run.duration_s);
    HIL_FUZZ_CHECK(controller.value->run.control_rate_hz == s.controller.run.control_rate_hz);
    HIL_FUZZ_CHECK(controller.value->kind == s.controller.kind);
  }
  if (controller) CheckRunUsable(controller.value->run);
  if (PlainUtf8(text)) (void)toml::parse(hil::config::Shield(text), std::string(kName));
  return 0;
}
