// hil-test: runs HIL test files (docs/hil_test.md) in one mode and gives a
// verdict per check: one console line each, JUnit XML, an HTML report.
//
//   hil-test FILE|DIR... --mode sim|lockstep|realtime [--out DIR] [--junit FILE]
//            [--html FILE] [--jobs N] [--set KEY=VALUE]... [--no-plot]
//
// Every file is read and validated before anything runs (a bad one: exit 2,
// nothing run). Exit codes: kExitCodes below.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/host/exit_codes.hpp"
#include "common/host/output_files.hpp"
#include "common/host/process_main.hpp"
#include "hil_plant/test_runner/report.hpp"
#include "hil_plant/test_runner/runner.hpp"
#include "hil_plant/test_runner/test_file.hpp"

#ifndef HIL_SOURCE_DIR
#define HIL_SOURCE_DIR "."
#endif

namespace {

namespace fs = std::filesystem;
namespace t = hil::plant::test;
using hil::host::ExitCode;

struct Args {
  std::vector<std::string> paths, sets;
  std::string mode, out, junit, html;
  unsigned jobs = 0;
  bool no_plot = false;
  std::string command;  // the command line as given
};

void DefineFlags(CLI::App& app, Args& a) {
  app.add_option("files", a.paths, "test files (TOML), or directories of them (*.toml)")
      ->required();
  app.add_option("--mode", a.mode, "sim, lockstep or realtime")
      ->required()
      ->check(CLI::IsMember(t::ModeNames()));
  app.add_option("--out", a.out, "the suite's directory (default out/hil-test-MODE)");
  app.add_option("--junit", a.junit, "write JUnit XML here");
  app.add_option("--html", a.html, "write the HTML report here (one file)");
  app.add_option("--jobs", a.jobs, "cases at once on this host (default: every core)")
      ->check(CLI::Range(1u, 256u));
  app.add_option("--set", a.sets,
                 "KEY=VALUE: a scenario key set in every case after its overrides (a TOML "
                 "value, e.g. controller.spsd.k_a=[0,0,0,0]); repeatable");
  app.add_flag("--no-plot", a.no_plot, "no figures (tools/plot) in the run directories");
}

struct Suite {
  std::vector<t::Case> cases;
};

// FILE, or every *.toml directly in DIR (sorted).
hil::config::Loaded<std::vector<std::string>> Files(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (!fs::is_directory(p, ec)) {
      files.push_back(p);
      continue;
    }
    std::vector<std::string> in_dir;
    for (const auto& e : fs::directory_iterator(p, ec)) {
      if (e.is_regular_file() && e.path().extension() == ".toml") {
        in_dir.push_back(e.path().string());
      }
    }
    if (in_dir.empty()) {
      return hil::config::Loaded<std::vector<std::string>>::Fail(
          hil::config::ConfigError{{p, "", "a directory with no test file (*.toml)"}});
    }
    std::sort(in_dir.begin(), in_dir.end());
    files.insert(files.end(), in_dir.begin(), in_dir.end());
  }
  hil::config::Loaded<std::vector<std::string>> out;
  out.value = std::move(files);
  return out;
}

hil::config::Loaded<Suite> Load(const Args& a) {
  using L = hil::config::Loaded<Suite>;
  std::vector<t::ExtraOverride> extra;
  for (const std::string& s : a.sets) {
    auto x = t::ParseExtraOverride(s);
    if (!x) return L::Fail(x.error);
    extra.push_back(*x.value);
  }
  auto files = Files(a.paths);
  if (!files) return L::Fail(files.error);
  Suite suite;
  std::set<std::string> names;
  for (const std::string& f : *files.value) {
    auto c = t::LoadCase(f, extra);
    if (!c) return L::Fail(c.error);
    if (!names.insert(c->name).second) {
      return L::Fail(hil::config::ConfigError{
          {f, "name", "\"" + c->name + "\" names another case of this run too"}});
    }
    suite.cases.push_back(std::move(*c.value));
  }
  const t::Mode mode = *t::ModeFromString(a.mode);
  if (std::none_of(suite.cases.begin(), suite.cases.end(),
                   [mode](const t::Case& c) { return c.Runs(mode); })) {
    return L::Fail(hil::config::ConfigError{
        {a.paths.front(), "modes", "no case names mode " + a.mode + ": nothing to run"}});
  }
  L out;
  out.value = std::move(suite);
  return out;
}

std::string SelfDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("build/host/bin") : exe.parent_path().string();
}

// `git describe` of the source tree, else the compile-time one.
std::string BuildId() {
  const std::string cmd =
      "git -C '" + std::string(HIL_SOURCE_DIR) + "' describe --always --dirty --tags 2>/dev/null";
  std::string id;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[256];
    while (fgets(buf, sizeof buf, p)) id += buf;
    pclose(p);
  }
  while (!id.empty() && (id.back() == '\n' || id.back() == '\r')) id.pop_back();
  return id.empty() ? "unknown (no git)" : id;
}

t::RunnerOptions OptionsFor(const Args& a) {
  t::RunnerOptions o;
  o.mode = *t::ModeFromString(a.mode);
  o.out = a.out.empty() ? "out/hil-test-" + a.mode : a.out;
  o.jobs = a.jobs ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  o.plot = !a.no_plot;
  o.bin_dir = SelfDir();
  const char* tools = std::getenv("HIL_TOOLS");
  o.tools_dir = tools && *tools ? tools : std::string(HIL_SOURCE_DIR) + "/tools";
  o.build_id = BuildId();
  o.command = a.command;
  if (const char* v = std::getenv("HIL_TEST_VCAN_TIMEOUT")) o.vcan_timeout_s = std::atof(v);
  return o;
}

hil::host::Status WriteReports(const Args& a, const std::vector<t::CaseResult>& results,
                               const t::RunnerOptions& o) {
  hil::host::Status s;
  if (!a.junit.empty()) s = hil::host::WriteTextFile(a.junit, t::JunitXml(results, a.mode));
  if (s && !a.html.empty()) {
    s = hil::host::WriteTextFile(a.html, t::HtmlReport(results, a.mode, o.build_id));
  }
  return s;
}

ExitCode Run(const Args& a, const Suite& suite) {
  const t::RunnerOptions o = OptionsFor(a);
  if (hil::host::Status s = hil::host::MakeDirectory(o.out); !s) {
    hil::host::PrintError("hil-test", s.Message());
    return ExitCode::kIoError;
  }
  std::fprintf(stderr, "hil-test: %zu case(s), mode %s, %u job(s), into %s\n", suite.cases.size(),
               a.mode.c_str(), o.jobs, o.out.c_str());
  const std::vector<t::CaseResult> results = t::RunCases(suite.cases, o);
  for (const t::CaseResult& r : results) {
    if (r.skipped) std::printf("SKIP  %s (not a %s case)\n", r.test->name.c_str(), a.mode.c_str());
    std::fputs(t::ConsoleLines(r).c_str(), stdout);
    if (!r.bundle_dir.empty()) std::printf("      bundle: %s\n", r.bundle_dir.c_str());
  }
  const t::Totals n = t::Count(results);
  std::printf(
      "hil-test: %zu case(s) run, %zu skipped; %zu check(s): %zu passed, %zu failed, "
      "%zu not evaluated\n",
      n.cases - n.skipped, n.skipped, n.checks, n.checks - n.failures - n.errors, n.failures,
      n.errors);
  if (hil::host::Status s = WriteReports(a, results, o); !s) {
    hil::host::PrintError("hil-test", s.Message());
    return ExitCode::kIoError;
  }
  return n.failures + n.errors == 0 ? ExitCode::kOk : ExitCode::kIoError;
}

constexpr const char* kExitCodes =
    "Exit codes: 0 every check passed, 1 a check failed or could not be evaluated (a run\n"
    "failed), or a report could not be written, 2 bad arguments or a bad test file (file, key,\n"
    "reason; nothing run).";

constexpr hil::host::Program<Args> kProgram{
    "hil-test", "hil-test: HIL test files run in one mode, a verdict per check", kExitCodes,
    DefineFlags, nullptr};

}  // namespace

int main(int argc, char** argv) {
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + t::ShellQuote(argv[i]);
  return hil::host::ProcessMain(
      kProgram, argc, argv,
      [&](Args& a) {
        a.command = command;
        return Load(a);
      },
      Run);
}
