// Every host program's main, once: flags -> load -> run -> exit code.
//
//   int main(int argc, char** argv) {
//     return hil::host::ProcessMain(kProgram, argc, argv, Load, Run);
//   }
//
// ProcessMain parses the command line (Program::define's flags; --help is
// exit 0 and ends with Program::exit_codes, a bad argument exit 2 with
// CLI11's message), checks what CLI11
// cannot (Program::check: a combination of flags), loads the input
// (Load(args) -> Result<T>; its error is exit 2, printed as
// "PROGRAM: FILE: KEY: REASON") and returns Run(args, value)'s exit code.
// HOST-ONLY.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "common/error/error.hpp"
#include "common/host/cli.hpp"
#include "common/host/exit_codes.hpp"

namespace hil::host {

template <typename Args>
struct Program {
  const char* name;                  // "hil-sim": the prefix of every message
  const char* title;                 // --help's first line
  const char* exit_codes;            // --help's last lines: every exit code and its meaning
  void (*define)(CLI::App&, Args&);  // the flags
  // A combination of flags CLI11 cannot check: the reason, "" when fine.
  std::string (*check)(const Args&) = nullptr;
  // Printed after a bad argument ("usage: NAME ..."); none: CLI11's hint.
  const char* usage = nullptr;
};

/// Prints "PROGRAM: MESSAGE" on stderr.
inline void PrintError(const char* program, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", program, message.c_str());
}

template <typename Args, typename Load, typename Run>
[[nodiscard]] int ProcessMain(const Program<Args>& p, int argc, char** argv, Load load, Run run) {
  Args a{};
  CLI::App app{p.title};
  app.footer(p.exit_codes);
  p.define(app, a);
  if (p.usage != nullptr) {
    const std::string usage = p.usage;
    app.failure_message([usage](const CLI::App*, const CLI::Error& e) {
      return std::string(e.what()) + "\n" + usage + "\n";
    });
  }
  if (const int rc = ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  if (p.check != nullptr) {
    if (const std::string bad = p.check(a); !bad.empty()) {
      PrintError(p.name, bad + "\nRun with --help for more information.");
      return ToInt(ExitCode::kBadInput);
    }
  }
  auto loaded = load(a);
  if (!loaded) {
    PrintError(p.name, loaded.error.Message());
    return ToInt(ExitCode::kBadInput);
  }
  return ToInt(run(a, *loaded.value));
}

}  // namespace hil::host
