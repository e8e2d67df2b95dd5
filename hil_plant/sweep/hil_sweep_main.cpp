// hil-sweep: many closed-loop runs (hil-sim's engine, metrics only) over the
// axes of a sweep specification (docs/sweep.md), on all cores here or as a
// Slurm job array with a dependent merge. `hil-sweep --help` lists the flags.
//
//   hil-sweep SPEC.toml --out DIR [--workers N]          DIR/sweep.csv, in process
//   hil-sweep SPEC.toml --out DIR --chunk I --chunks K   DIR/shard-I.csv (one array task)
//   hil-sweep SPEC.toml --merge DIR --chunks K           DIR/sweep.csv from the shards
//   hil-sweep SPEC.toml --out DIR --slurm --array-chunks K [--partition P] [--account A]
//             [--time T] [--cpus-per-task C] [--array-limit M] [--slurm-dry-run]
//   hil-sweep SPEC.toml --list                           the runs and their values
//
// Exit codes: kExitCodes below (common/host/exit_codes.hpp; --help lists them).
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/host/cli.hpp"
#include "common/host/exit_codes.hpp"
#include "common/host/output_files.hpp"
#include "common/host/process_main.hpp"
#include "hil_plant/sweep/sweep_spec.hpp"
#include "hil_plant/sweep/sweep_table.hpp"

namespace {

using hil::host::ExitCode;
namespace sweep = hil::plant::sweep;

struct Args {
  std::string spec, out, merge, partition, account, time_limit;
  int workers = 0;
  int64_t chunk = -1, chunks = 0, array_chunks = 0, array_limit = 0, cpus_per_task = 1;
  bool slurm = false, dry_run = false, list = false, quiet = false;
};

void DefineFlags(CLI::App& app, Args& a) {
  app.add_option("spec", a.spec, "sweep specification (TOML, docs/sweep.md)")->required();
  app.add_option("--out", a.out, "output directory (sweep.csv, or shard-I.csv with --chunk)");
  app.add_option("--workers", a.workers, "worker threads (default: the cores)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--chunk", a.chunk, "run only array task I's slice (0-based)")
      ->check(CLI::Range(int64_t{0}, int64_t{10'000'000}));
  app.add_option("--chunks", a.chunks, "number of slices (array tasks)")
      ->check(CLI::Range(int64_t{1}, int64_t{10'000'000}));
  app.add_option("--merge", a.merge, "merge DIR/shard-*.csv into DIR/sweep.csv (needs --chunks)");
  app.add_flag("--slurm", a.slurm, "write DIR/job.sh and DIR/merge.sh and submit them (sbatch)");
  app.add_option("--array-chunks", a.array_chunks, "--slurm: array tasks (K)")
      ->check(CLI::Range(int64_t{1}, int64_t{10'000'000}));
  app.add_option("--partition", a.partition, "--slurm: sbatch --partition");
  app.add_option("--account", a.account, "--slurm: sbatch --account");
  app.add_option("--time", a.time_limit, "--slurm: sbatch --time per array task (e.g. 00:30:00)");
  app.add_option("--cpus-per-task", a.cpus_per_task,
                 "--slurm: sbatch --cpus-per-task (each task's --workers)")
      ->check(CLI::Range(int64_t{1}, int64_t{1024}));
  app.add_option("--array-limit", a.array_limit, "--slurm: at most M array tasks at once (%M)")
      ->check(CLI::Range(int64_t{1}, int64_t{10'000'000}));
  app.add_flag("--slurm-dry-run", a.dry_run, "--slurm: write the scripts, do not submit");
  app.add_flag("--list", a.list, "print the runs (index, controller, axis values) and exit");
  app.add_flag("--quiet", a.quiet, "no progress");
}

std::string CheckFlags(const Args& a) {
  const int modes = int(!a.merge.empty()) + int(a.slurm) + int(a.list);
  if (modes > 1) return "--merge, --slurm and --list exclude each other";
  if (a.list) return "";
  if (!a.merge.empty()) {
    if (a.chunks < 1) return "--merge needs --chunks K (the array's task count)";
    if (!a.out.empty() || a.chunk >= 0) return "--merge DIR takes no --out or --chunk";
    return "";
  }
  if (a.out.empty()) return "--out DIR is required";
  if (a.slurm) {
    if (a.array_chunks < 1) return "--slurm needs --array-chunks K";
    if (a.chunk >= 0 || a.chunks > 0) return "--slurm writes its own --chunk/--chunks";
    return "";
  }
  if (a.dry_run || a.array_chunks || !a.partition.empty() || !a.account.empty() ||
      !a.time_limit.empty() || a.array_limit) {
    return "--array-chunks, --partition, --account, --time, --array-limit and --slurm-dry-run "
           "are for --slurm";
  }
  if ((a.chunk >= 0) != (a.chunks > 0)) return "--chunk and --chunks go together";
  if (a.chunk >= 0 && a.chunk >= a.chunks) return "--chunk must be below --chunks";
  return "";
}

int Workers(const Args& a) {
  if (a.workers > 0) return a.workers;
  const unsigned n = std::thread::hardware_concurrency();
  return n ? static_cast<int>(n) : 1;
}

std::string Quote(const std::string& s) {  // for a POSIX shell
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Absolute(const std::string& p) {
  char buf[PATH_MAX];
  if (realpath(p.c_str(), buf)) return buf;
  return p;
}

std::string SelfExe() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "hil-sweep";
  buf[n] = '\0';
  return buf;
}

// Runs `cmd` (sbatch); its stdout, or false when it failed.
bool Capture(const std::string& cmd, std::string* out) {
  std::FILE* p = popen(cmd.c_str(), "r");
  if (!p) return false;
  char buf[256];
  out->clear();
  while (std::fgets(buf, sizeof buf, p)) *out += buf;
  return pclose(p) == 0;
}

// sbatch --parsable prints "JOBID" or "JOBID;CLUSTER".
std::string JobId(const std::string& parsable) {
  std::string id;
  for (char c : parsable) {
    if (c == ';' || c == '\n') break;
    id += c;
  }
  return id;
}

// User + system CPU time of this process so far [s].
double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

class Progress {
 public:
  Progress(uint64_t n, bool quiet) : n_(n), quiet_(quiet) {}
  void operator()(uint64_t k) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    if (k != n_ && now - last_ < std::chrono::seconds(2)) return;
    last_ = now;
    std::fprintf(stderr, "hil-sweep: %llu / %llu runs\n", static_cast<unsigned long long>(k),
                 static_cast<unsigned long long>(n_));
  }

 private:
  uint64_t n_;
  bool quiet_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

ExitCode RunRange(const sweep::Expander& ex, const Args& a) {
  const uint64_t runs = ex.spec().runs();
  const sweep::Range range = a.chunk >= 0 ? sweep::ChunkRange(runs, a.chunk, a.chunks)
                                          : sweep::Range{0, runs};
  if (const hil::host::Status made = hil::host::MakeDirectory(a.out); !made) {
    hil::host::PrintError("hil-sweep", made.Message());
    return ExitCode::kIoError;
  }
  const int workers = Workers(a);
  Progress progress(range.last - range.first, a.quiet);
  const double cpu0_s = CpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  const sweep::PoolResult r = sweep::RunPool(ex, range.first, range.last, workers, std::ref(progress));
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_s = CpuSeconds() - cpu0_s;
  if (!r.error.empty()) {
    std::fprintf(stderr, "hil-sweep: %s\n", r.error.c_str());
    return ExitCode::kRunFailed;
  }
  std::string table = sweep::Header(ex.spec()) + "\n";
  for (const std::string& row : r.rows) table += row + "\n";
  const std::string path =
      a.chunk >= 0 ? sweep::ShardPath(a.out, a.chunk) : a.out + "/sweep.csv";
  if (std::string err; !sweep::WriteAtomically(path, table, &err)) {
    std::fprintf(stderr, "hil-sweep: %s\n", err.c_str());
    return ExitCode::kIoError;
  }
  // CPU time against wall time: how many cores the sweep had on average (a
  // speed-up below the worker count with fewer cores than workers busy means
  // other processes held them).
  std::printf("hil-sweep: cpu %.2f s, %.2f cores busy on average\n", cpu_s,
              wall_s > 0 ? cpu_s / wall_s : 0.0);
  std::printf("hil-sweep: %llu runs (%llu..%llu of %llu) on %d workers in %.2f s (%.2f runs/s)\n",
              static_cast<unsigned long long>(range.last - range.first),
              static_cast<unsigned long long>(range.first),
              static_cast<unsigned long long>(range.last ? range.last - 1 : 0),
              static_cast<unsigned long long>(runs), workers, wall_s,
              wall_s > 0 ? static_cast<double>(range.last - range.first) / wall_s : 0.0);
  if (r.failed_runs) {
    std::printf("hil-sweep: %llu runs did not complete (completed = 0 in their rows)\n",
                static_cast<unsigned long long>(r.failed_runs));
  }
  std::printf("hil-sweep: wrote %s\n", path.c_str());
  return ExitCode::kOk;
}

ExitCode Merge(const sweep::Expander& ex, const Args& a) {
  const sweep::MergeResult m = sweep::MergeShards(ex, a.merge, static_cast<uint64_t>(a.chunks));
  if (!m.bad.empty()) {
    std::string list;
    for (uint64_t c : m.bad) list += (list.empty() ? "" : ",") + std::to_string(c);
    for (const std::string& why : m.why) std::fprintf(stderr, "hil-sweep: %s\n", why.c_str());
    // A table of an earlier merge would pass for this one's: remove it.
    (void)std::remove((a.merge + "/sweep.csv").c_str());
    std::fprintf(stderr,
                 "hil-sweep: %zu of %lld array tasks did not deliver their shard: %s; no sweep.csv "
                 "written\n"
                 "hil-sweep: resubmit only those, then merge again:\n"
                 "  j=$(sbatch --parsable --array=%s %s) && sbatch --dependency=afterok:${j%%%%;*} %s\n",
                 m.bad.size(), static_cast<long long>(a.chunks), list.c_str(), list.c_str(),
                 Quote(a.merge + "/job.sh").c_str(), Quote(a.merge + "/merge.sh").c_str());
    return ExitCode::kRunFailed;
  }
  std::string err;
  const std::string path = a.merge + "/sweep.csv";
  if (!sweep::WriteAtomically(path, m.table, &err)) {
    std::fprintf(stderr, "hil-sweep: %s\n", err.c_str());
    return ExitCode::kIoError;
  }
  std::printf("hil-sweep: merged %lld shards (%llu runs) into %s\n",
              static_cast<long long>(a.chunks),
              static_cast<unsigned long long>(ex.spec().runs()), path.c_str());
  return ExitCode::kOk;
}

ExitCode Slurm(const sweep::Expander& ex, const Args& a) {
  hil::host::Status made = hil::host::MakeDirectory(a.out);
  if (made) made = hil::host::MakeDirectory(a.out + "/logs");
  if (!made) {
    hil::host::PrintError("hil-sweep", made.Message());
    return ExitCode::kIoError;
  }
  const std::string dir = Absolute(a.out);
  const std::string exe = SelfExe(), spec = Absolute(a.spec);
  const long long k = a.array_chunks;
  const uint64_t runs = ex.spec().runs();
  if (static_cast<uint64_t>(k) > runs) {
    std::fprintf(stderr, "hil-sweep: --array-chunks %lld is more than the %llu runs\n", k,
                 static_cast<unsigned long long>(runs));
    return ExitCode::kBadInput;
  }
  std::string common = "#SBATCH --job-name=hil-sweep\n";
  if (!a.partition.empty()) common += "#SBATCH --partition=" + a.partition + "\n";
  if (!a.account.empty()) common += "#SBATCH --account=" + a.account + "\n";
  if (!a.time_limit.empty()) common += "#SBATCH --time=" + a.time_limit + "\n";
  const std::string job =
      "#!/bin/bash\n"
      "# One array task of the sweep " + spec + ": its slice of the " + std::to_string(runs) +
      " runs into shard-$SLURM_ARRAY_TASK_ID.csv.\n"
      "# Written by hil-sweep --slurm; submit as sbatch --array=0-" + std::to_string(k - 1) +
      " (or --array=I,J to redo tasks).\n" + common +
      "#SBATCH --cpus-per-task=" + std::to_string(a.cpus_per_task) + "\n"
      "#SBATCH --output=" + dir + "/logs/task-%A_%a.out\n"
      "set -eu\n"
      "exec " + Quote(exe) + " " + Quote(spec) + " --out " + Quote(dir) +
      " --chunk \"$SLURM_ARRAY_TASK_ID\" --chunks " + std::to_string(k) +
      " --workers \"${SLURM_CPUS_PER_TASK:-1}\" --quiet\n";
  const std::string merge =
      "#!/bin/bash\n"
      "# Merges the shards of " + dir + " into sweep.csv (hil-sweep --merge); written by\n"
      "# hil-sweep --slurm, submitted with --dependency=afterok on the array.\n" + common +
      "#SBATCH --output=" + dir + "/logs/merge-%j.out\n"
      "set -eu\n"
      "exec " + Quote(exe) + " " + Quote(spec) + " --merge " + Quote(dir) + " --chunks " +
      std::to_string(k) + "\n";
  hil::host::Status written = hil::host::WriteTextFile(dir + "/job.sh", job);
  if (written) written = hil::host::WriteTextFile(dir + "/merge.sh", merge);
  if (!written) {
    hil::host::PrintError("hil-sweep", written.Message());
    return ExitCode::kIoError;
  }
  std::string array = "0-" + std::to_string(k - 1);
  if (a.array_limit) array += "%" + std::to_string(a.array_limit);
  const std::string submit = "sbatch --parsable --array=" + array + " " + Quote(dir + "/job.sh");
  std::printf("hil-sweep: %llu runs in %lld array tasks; wrote %s/job.sh, %s/merge.sh\n",
              static_cast<unsigned long long>(runs), k, dir.c_str(), dir.c_str());
  if (a.dry_run) {
    std::printf("hil-sweep: dry run; submit with:\n  j=$(%s) && sbatch --parsable "
                "--dependency=afterok:${j%%%%;*} %s\n",
                submit.c_str(), Quote(dir + "/merge.sh").c_str());
    return ExitCode::kOk;
  }
  std::string out;
  if (!Capture(submit, &out) || JobId(out).empty()) {
    std::fprintf(stderr, "hil-sweep: %s failed: %s\n", submit.c_str(), out.c_str());
    return ExitCode::kIoError;
  }
  const std::string array_id = JobId(out);
  const std::string submit_merge = "sbatch --parsable --dependency=afterok:" + array_id + " " +
                                   Quote(dir + "/merge.sh");
  if (!Capture(submit_merge, &out) || JobId(out).empty()) {
    std::fprintf(stderr, "hil-sweep: %s failed: %s (array job %s is queued)\n",
                 submit_merge.c_str(), out.c_str(), array_id.c_str());
    return ExitCode::kIoError;
  }
  const std::string merge_id = JobId(out);
  std::printf("hil-sweep: array job %s, merge job %s (afterok); follow: squeue -j %s,%s; "
              "table: %s/sweep.csv\n",
              array_id.c_str(), merge_id.c_str(), array_id.c_str(), merge_id.c_str(), dir.c_str());
  std::printf("array_job=%s\nmerge_job=%s\n", array_id.c_str(), merge_id.c_str());
  return ExitCode::kOk;
}

ExitCode List(const sweep::Expander& ex) {
  const sweep::Spec& s = ex.spec();
  std::printf("run,point,seed,controller");
  for (const auto& axis : s.axes) std::printf(",%s", axis.name.c_str());
  std::printf("\n");
  for (uint64_t i = 0; i < s.runs(); ++i) std::printf("%s\n", sweep::RowKey(s, i).c_str());
  return ExitCode::kOk;
}

// Every run's scenario passes the scenario loader before anything runs or
// is submitted: a bad value is exit 2 here, not a failed task later.
hil::config::Loaded<std::shared_ptr<const sweep::Expander>> Load(const Args& a) {
  auto spec = sweep::LoadSpec(a.spec);
  if (!spec) return {std::nullopt, spec.error};
  auto ex = sweep::Expander::Make(*spec.value);
  if (!ex) return ex;
  for (uint64_t i = 0; i < (*ex)->spec().runs(); ++i) {
    auto plan = (*ex)->Plan(i);
    if (!plan) return {std::nullopt, plan.error};
  }
  return ex;
}

ExitCode Run(const Args& a, const std::shared_ptr<const sweep::Expander>& ex) {
  const sweep::Expander& expander = *ex;
  if (a.list) return List(expander);
  if (!a.merge.empty()) return Merge(expander, a);
  if (a.slurm) return Slurm(expander, a);
  return RunRange(expander, a);
}

constexpr const char* kExitCodes =
    "Exit codes: 0 ok, 1 I/O error (or sbatch failed), 2 bad arguments or spec (nothing\n"
    "written), 5 the merge found a missing or incomplete shard (named by its array index), or\n"
    "a run's scenario failed to load.";

constexpr hil::host::Program<Args> kProgram{
    "hil-sweep", "hil-sweep: closed-loop runs over a sweep specification, in process or on Slurm",
    kExitCodes, DefineFlags, CheckFlags};

}  // namespace

int main(int argc, char** argv) { return hil::host::ProcessMain(kProgram, argc, argv, Load, Run); }
