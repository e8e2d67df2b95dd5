// Running the cases of a suite (runner.hpp).
#include "hil_plant/test_runner/runner.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <thread>

#include "common/host/output_files.hpp"

extern char** environ;

namespace hil::plant::test {
namespace {

namespace fs = std::filesystem;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// One case's files and what was run for it.
struct Work {
  const Case* c = nullptr;
  std::string dir, scenario, run_dir, sim_dir;
  std::vector<std::string> against_files, against_dirs;  // per check ("" if none)
  std::vector<std::string> commands;                     // as run, for the bundle
  std::string run_error;                                 // the run did not complete
  double wall_s = 0;
};

std::string Joined(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& a : argv) s += (s.empty() ? "" : " ") + ShellQuote(a);
  return s;
}

// The case's directory with its resolved scenario (and each against scenario).
host::Status Prepare(const Case& c, const RunnerOptions& o, Work& w) {
  w.c = &c;
  w.dir = o.out + "/" + c.name;
  w.run_dir = w.dir + "/run";
  w.sim_dir = w.dir + "/sim";
  std::error_code ec;
  fs::remove_all(w.dir + "/bundle", ec);
  host::Status s = host::MakeDirectory(w.dir);
  w.scenario = w.dir + "/" + fs::path(c.scenario_file).stem().string() + ".toml";
  if (s) s = host::WriteTextFile(w.scenario, c.scenario_text);
  for (const Check& k : c.checks) {
    const bool against = k.kind == CheckKind::kRmsErrorRatio;
    w.against_files.push_back(against ? w.dir + "/against-" + k.name + ".toml" : "");
    w.against_dirs.push_back(against ? w.dir + "/against-" + k.name : "");
    if (s && against) s = host::WriteTextFile(w.against_files.back(), k.against_text);
  }
  return s;
}

// hil-sim on `scenario` into `dir`; "" or why it failed.
std::string RunSim(Work& w, const RunnerOptions& o, const std::string& scenario,
                   const std::string& dir) {
  const std::vector<std::string> argv = {o.bin_dir + "/hil-sim", scenario, "--out", dir, "--quiet"};
  w.commands.push_back(Joined(argv));
  const int rc = Spawn(argv, dir + ".log");
  if (rc == 0) return "";
  return "hil-sim exited " + std::to_string(rc) + " (" + dir + ".log)";
}

// The host-side runs of a case: sim's own run, or lockstep's hil-sim
// reference; and every against run.
void RunHostSide(Work& w, const RunnerOptions& o) {
  const double t0 = Now();
  if (o.mode == Mode::kSim) {
    w.run_error = RunSim(w, o, w.scenario, w.run_dir);
  } else if (o.mode == Mode::kLockstep) {
    const std::string e = RunSim(w, o, w.scenario, w.sim_dir);
    if (!e.empty()) w.run_error = "the hil-sim reference failed: " + e;
  }
  for (std::size_t i = 0; i < w.against_files.size(); ++i) {
    if (w.against_files[i].empty()) continue;
    const std::string e = RunSim(w, o, w.against_files[i], w.against_dirs[i]);
    if (!e.empty() && w.run_error.empty()) w.run_error = "the against run failed: " + e;
  }
  w.wall_s += Now() - t0;
}

// run-hil records the bus (candump) only for a case that checks the record:
// under User-Mode Linux the recorder costs about as much as the run.
std::vector<std::string> RunHilArgv(const Work& w, const RunnerOptions& o) {
  std::vector<std::string> argv = {o.tools_dir + "/run-hil",
                                   w.scenario,
                                   std::string("--") + ToString(o.mode),
                                   "--out",
                                   w.run_dir,
                                   "--no-plot",
                                   "--quiet"};
  const auto& checks = w.c->checks;
  if (std::none_of(checks.begin(), checks.end(),
                   [](const Check& k) { return k.kind == CheckKind::kBusRecordComplete; })) {
    argv.push_back("--no-candump");
  }
  for (const std::string& f : w.c->live_faults) {
    argv.push_back("--fault-at");
    argv.push_back(f);
  }
  return argv;
}

// Every bus case in one tools/vcan exec session: one run-hil per case, each
// writing its exit code and wall time next to its run directory.
void RunOverBus(std::vector<Work>& works, const RunnerOptions& o) {
  std::vector<Work*> todo;
  for (Work& w : works) {
    if (w.run_error.empty()) todo.push_back(&w);
  }
  if (todo.empty()) return;
  const std::string script = o.out + "/.hil-test-bus.sh";
  std::string text = "#!/usr/bin/env bash\nexport HIL_BIN=" + ShellQuote(o.bin_dir) + "\n";
  for (Work* w : todo) {
    const std::vector<std::string> argv = RunHilArgv(*w, o);
    w->commands.push_back("tools/vcan exec -- " + Joined(argv));
    text += "echo \"hil-test: " + w->c->name + " over the bus ($(date +%T))\" >&2\n";
    text += "s=$(date +%s.%N)\n" + Joined(argv) + " > " + ShellQuote(w->dir + "/run-hil.log") +
            " 2>&1\necho $? $s $(date +%s.%N) > " + ShellQuote(w->dir + "/run-hil.rc") + "\n";
  }
  for (Work* w : todo) fs::remove(w->dir + "/run-hil.rc");
  if (host::Status s = host::WriteTextFile(script, text); !s) {
    for (Work* w : todo) w->run_error = s.Message();
    return;
  }
  fs::permissions(script, fs::perms::owner_all, fs::perm_options::add);
  const int rc = Spawn({o.tools_dir + "/vcan", "exec", "--timeout",
                        std::to_string(static_cast<long>(o.vcan_timeout_s)), "--", script},
                       o.out + "/vcan-session.log");
  for (Work* w : todo) {
    std::ifstream in(w->dir + "/run-hil.rc");
    int run_rc = -1;
    double start = 0, end = 0;
    if (!(in >> run_rc >> start >> end)) {
      w->run_error = "the bus session ended (tools/vcan exit " + std::to_string(rc) + ", " + o.out +
                     "/vcan-session.log) before this case ran";
    } else if (run_rc != 0) {
      w->run_error =
          "tools/run-hil exited " + std::to_string(run_rc) + " (" + w->dir + "/run-hil.log)";
    }
    w->wall_s += end - start;
  }
}

std::vector<std::string> Pngs(const std::string& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".png") v.push_back(e.path().string());
  }
  std::sort(v.begin(), v.end());
  return v;
}

std::string CopyInto(const std::string& from, const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(from)) return "";
  fs::copy_file(from, dir + "/" + fs::path(from).filename().string(),
                fs::copy_options::overwrite_existing, ec);
  return ec ? from + ": " + ec.message() : "";
}

// The reproduction bundle of a failed case (the test file in test/: it may
// share the resolved scenario's file name).
std::string Bundle(const Work& w, const RunnerOptions& o) {
  const std::string b = w.dir + "/bundle";
  host::Status s = host::MakeDirectory(b + "/test");
  if (!s) return s.Message();
  std::string why = CopyInto(w.c->file, b + "/test");
  for (const std::string& f : {w.scenario, w.run_dir + "/scenario.json", w.run_dir + "/candump.log",
                               w.run_dir + "/metrics.json"}) {
    const std::string e = CopyInto(f, b);
    if (why.empty()) why = e;
  }
  std::string cmd = "# hil-test, as run:\n" + o.command + "\n# the case's runs:\n";
  for (const std::string& c : w.commands) cmd += c + "\n";
  s = host::WriteTextFile(b + "/command.txt", cmd);
  if (s) s = host::WriteTextFile(b + "/build.txt", o.build_id);
  return why.empty() && !s ? s.Message() : why;
}

host::Json ResultJson(const CaseResult& r, const std::string& mode) {
  host::Json checks = host::Json::array();
  for (const Outcome& x : r.outcomes) {
    checks.push_back({{"name", x.name},
                      {"kind", x.kind},
                      {"claim", x.claim},
                      {"value", x.value ? host::NumberOrNull(*x.value) : host::Json(nullptr)},
                      {"value_text", x.value_text},
                      {"bound", x.bound_text},
                      {"verdict", ToString(x.verdict)},
                      {"message", x.message}});
  }
  return host::Json{{"case", r.test->name},   {"file", r.test->file}, {"mode", mode},
                    {"failed", r.Failed()},   {"wall_s", r.wall_s},   {"run_dir", r.run_dir},
                    {"bundle", r.bundle_dir}, {"checks", checks}};
}

// Figures, checks, the bundle and results.json of one case whose runs ended.
CaseResult Finish(Work& w, const RunnerOptions& o) {
  const double t0 = Now();
  CaseResult r;
  r.test = w.c;
  r.run_dir = w.run_dir;
  if (!w.run_error.empty()) {
    r.outcomes = AllErrors(*w.c, w.run_error);
  } else {
    RunFiles f;
    f.run_dir = w.run_dir;
    f.sim_dir = w.sim_dir;
    f.against_dirs = w.against_dirs;
    f.torque_limit_Nm = w.c->scenario.plant.params.torque_limit_Nm;
    f.control_rate_hz = w.c->scenario.controller.run.control_rate_hz;
    r.outcomes = Evaluate(*w.c, f);
    if (o.plot &&
        Spawn({o.tools_dir + "/plot", w.run_dir, "--out", w.run_dir}, w.dir + "/plot.log") == 0) {
      r.pngs = Pngs(w.run_dir);
    }
  }
  if (r.Failed()) {
    r.bundle_dir = w.dir + "/bundle";
    if (const std::string e = Bundle(w, o); !e.empty()) r.bundle_dir += " (incomplete: " + e + ")";
  }
  w.wall_s += Now() - t0;
  r.wall_s = w.wall_s;
  (void)host::WriteJsonFile(w.dir + "/results.json", ResultJson(r, ToString(o.mode)));
  return r;
}

}  // namespace

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

int Spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int e = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (e != 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 127;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 127;
}

void ParallelFor(std::size_t n, unsigned jobs, const std::function<void(std::size_t)>& fn) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> pool;
  const std::size_t k = std::min<std::size_t>(std::max(1u, jobs), n);
  for (std::size_t i = 1; i < k; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

std::vector<CaseResult> RunCases(const std::vector<Case>& cases, const RunnerOptions& o) {
  std::vector<Case> run;  // each case with the checks of this mode
  for (const Case& c : cases) {
    if (c.Runs(o.mode)) run.push_back(c.For(o.mode));
  }
  std::vector<Work> works(run.size());
  for (std::size_t i = 0; i < run.size(); ++i) {
    if (host::Status s = Prepare(run[i], o, works[i]); !s) works[i].run_error = s.Message();
  }
  ParallelFor(works.size(), o.jobs, [&](std::size_t i) {
    if (works[i].run_error.empty()) RunHostSide(works[i], o);
  });
  if (o.mode != Mode::kSim) RunOverBus(works, o);
  std::vector<CaseResult> done(works.size());
  ParallelFor(works.size(), o.jobs, [&](std::size_t i) { done[i] = Finish(works[i], o); });
  std::vector<CaseResult> out;
  std::size_t k = 0;
  for (const Case& c : cases) {
    if (c.Runs(o.mode)) {
      out.push_back(std::move(done[k++]));
      out.back().test = &c;  // `run` ends here
    } else {
      CaseResult r;
      r.test = &c;
      r.skipped = true;
      out.push_back(std::move(r));
    }
  }
  return out;
}

}  // namespace hil::plant::test
