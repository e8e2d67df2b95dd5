// hil-replay: a recorded bus log's States fed to the firmware's control task,
// its Commands diffed against the recorded ones bit for bit (replay.hpp); the
// first period that differs is named, both payloads decoded.
//
//   hil-replay RECORD [--scenario FILE] [--scalar double|float|fixed] [--rate HZ]
//              [--node N] [--compensation off|fixed|measured] [--compensation-s L]
//              [--sil IMAGE.elf [--run-qemu PATH]]
//
// RECORD is a candump -L log or a run directory (tools/run-hil --out DIR:
// its candump.log, scenario.json and firmware.json's scalar).
// Exit codes: kExitCodes below.
#include <sys/stat.h>

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>

#include "common/config/law_config.hpp"
#include "common/host/cli.hpp"
#include "common/host/output_files.hpp"
#include "common/host/process_main.hpp"
#include "common/host/scalar_kind.hpp"
#include "firmware/platform/linux/replay/candump_log.hpp"
#include "firmware/platform/linux/replay/replay.hpp"
#include "firmware/platform/linux/replay/replay_scenario.hpp"
#include "firmware/platform/linux/replay/sil_replay.hpp"

namespace {

using hil::host::ExitCode;
using hil::replay::ReplayReport;

constexpr double kMaxRateHz = 1e6;  // [Hz]
constexpr int kMaxNode = 15;

struct Args {
  std::string record, scenario;
  hil::host::ScalarKind scalar = hil::host::ScalarKind::kDouble;
  const CLI::App* app = nullptr;  // to tell whether --scalar was given
  double rate_hz = 0;             // 0: the scenario's
  int node = -1;                  // -1: the scenario's
  std::string compensation;       // "": the scenario's
  double compensation_s = -1;     // < 0: the scenario's [s]
  std::string sil;                // --sil IMAGE: also replay on the STM32 replay image
  std::string run_qemu = HIL_RUN_QEMU;
};

void DefineFlags(CLI::App& app, Args& a) {
  using hil::host::FiniteIn;
  app.add_option("record", a.record,
                 "the bus record: a candump -L log, or a run directory (its candump.log)")
      ->required();
  app.add_option("--scenario", a.scenario,
                 "the scenario the firmware ran: a TOML file or a run's scenario.json "
                 "(default: the run directory's scenario.json)");
  hil::host::AddScalarFlag(app, a.scalar);
  a.app = &app;
  app.add_option("--rate", a.rate_hz, "the firmware's control rate [Hz] instead of the scenario's")
      ->check(FiniteIn(0.0, kMaxRateHz, false));
  app.add_option("--node", a.node, "the firmware's node id instead of the scenario's")
      ->check(CLI::Range(0, kMaxNode));
  app.add_option("--compensation", a.compensation,
                 "latency compensation instead of the scenario's: off, fixed or measured")
      ->check(CLI::IsMember({"off", "fixed", "measured"}));
  app.add_option("--compensation-s", a.compensation_s,
                 "the latency compensated [s] instead of the scenario's")
      ->check(FiniteIn(0.0, 0.01));
  app.add_option("--sil", a.sil,
                 "also replay the batches on the STM32 replay image (hil-mcu-replay-float/fixed "
                 "of the mcu tree) under QEMU; its scenario and scalar must be the record's")
      ->check(CLI::ExistingFile);
  app.add_option("--run-qemu", a.run_qemu, "tools/run-qemu, which runs the --sil image")
      ->capture_default_str();
}

bool IsDirectory(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// What the replay runs on.
struct Input {
  hil::replay::CandumpLog log;
  hil::config::ControllerSide c;
  hil::host::ScalarKind scalar = hil::host::ScalarKind::kDouble;
  double rate_hz = 0;
  std::string scenario_file;
};
using Loaded = hil::host::Result<Input>;

Loaded Fail(const std::string& file, const std::string& key, const std::string& reason) {
  return Loaded::Fail(hil::host::Error{file, key, reason});
}

// The run directory's firmware.json "scalar" (if any) when --scalar is not given.
std::string ScalarOfRun(const std::string& dir, hil::host::ScalarKind& scalar) {
  std::ifstream in(dir + "/firmware.json");
  if (!in) return "";
  const hil::host::Json j = hil::host::Json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("scalar")) return "";
  const auto kind = j["scalar"].is_string()
                        ? hil::host::ParseScalarKind(j["scalar"].get<std::string>())
                        : std::nullopt;
  if (!kind) return "not double, float or fixed: " + j["scalar"].dump();
  scalar = *kind;
  return "";
}

// The scenario's controller side with the firmware's options applied.
std::optional<hil::host::Error> ApplyOptions(const Args& a, Input& in) {
  hil::config::ControllerSide& c = in.c;
  if (a.node >= 0) c.run.node_id = a.node;
  if (!a.compensation.empty()) {
    for (const auto& n : hil::fields::EnumTable<hil::control::LatencyCompensation>::kNames) {
      if (a.compensation == n.key) c.compensation = n.value;
    }
  }
  if (a.compensation_s >= 0) c.compensation_latency_s = a.compensation_s;
  if (c.compensation == hil::control::LatencyCompensation::kFixed &&
      c.compensation_latency_s <= 0) {
    return hil::host::Error{"--compensation", "", "fixed needs a latency > 0 (--compensation-s)"};
  }
  in.rate_hz = a.rate_hz > 0 ? a.rate_hz : c.run.control_rate_hz;
  if (a.rate_hz > 0) {
    hil::config::RunSettings run = c.run;
    hil::config::RunOrigin origin;
    run.control_rate_hz = a.rate_hz;
    origin.rate = hil::config::RunOrigin::Flag("--rate", origin.rate);
    if (run.log_rate_hz > run.control_rate_hz) run.log_rate_hz = run.control_rate_hz;
    if (auto e = hil::config::CheckRun(run, in.scenario_file, origin)) return *e;
  }
  return std::nullopt;
}

Loaded Load(const Args& a) {
  Input in;
  const bool dir = IsDirectory(a.record);
  const std::string log_path = dir ? a.record + "/candump.log" : a.record;
  in.scenario_file = !a.scenario.empty() ? a.scenario : dir ? a.record + "/scenario.json" : "";
  struct stat st {};
  if (stat(log_path.c_str(), &st) != 0) {
    return Fail(log_path, "", "cannot read the bus log: no such file");
  }
  if (in.scenario_file.empty()) {
    return Fail(a.record, "--scenario", "a log file needs the scenario the firmware ran");
  }
  auto side = hil::replay::LoadReplayScenario(in.scenario_file);
  if (!side) return Loaded::Fail(side.error);
  in.c = *side;
  in.scalar = a.scalar;
  if (dir && a.app->count("--scalar") == 0) {
    if (std::string bad = ScalarOfRun(a.record, in.scalar); !bad.empty()) {
      return Fail(a.record + "/firmware.json", "scalar", bad);
    }
  }
  if (auto e = ApplyOptions(a, in)) return Loaded::Fail(*e);
  auto log = hil::replay::ReadCandump(log_path);
  if (!log) return Loaded::Fail(log.error);
  in.log = std::move(*log);
  return Loaded::Ok(std::move(in));
}

// Why the record cannot be replayed ("" if it can): no State, no start taken.
std::string Unusable(const Input& in, const ReplayReport& r, int64_t period_ns) {
  const auto node = static_cast<unsigned>(in.c.run.node_id);
  if (r.states == 0) {
    return "no valid State frame of node " + std::to_string(node) + " in " +
           std::to_string(in.log.frames.size()) + " frames (the wrong node? --node)";
  }
  if (r.command_gaps > 0) {
    return std::to_string(r.gap_line) + ": the record misses Commands the firmware sent: the " +
           "Command counter jumps from " + std::to_string(r.gap_from) + " to " +
           std::to_string(r.gap_to) + " (" + std::to_string(r.command_gaps) +
           " jump(s) in all; candump dropped frames? tools/internal/hil-report checks a record)";
  }
  if (r.started) return "";
  if (!r.start_seen) {
    return "no RunControl start of node " + std::to_string(node) + " (candump started late?)";
  }
  const hil::protocol::RunControlMsg& rc = r.first_start;
  if (rc.command == hil::protocol::RunCommand::kStartRealTime) {
    return "a real-time record: hil-replay replays lockstep records (in real time the step "
           "index and the latency estimate come from the firmware's clock, not the record)";
  }
  return "the record's start announces a period of " + std::to_string(rc.period_ns) +
         " ns, the firmware's " + std::to_string(period_ns) +
         " ns: pass --rate if the firmware ran with one";
}

void PrintDifference(const ReplayReport& r, double period_s) {
  const hil::replay::CommandDifference& d = *r.first_difference;
  std::printf("hil-replay: first difference: Command %" PRIu64 ", period %u (t = %.6f s)", d.index,
              d.period, d.period * period_s);
  if (d.recorded) {
    std::printf(", record line %zu (%.6f s after the start)", d.line, 1e-9 * d.record_ns);
  }
  std::printf("\n");
  auto side = [](const char* who, bool has, const hil::protocol::CanFrame& f) {
    if (has) {
      std::printf("  %s: %s  %s\n", who, hil::replay::FrameText(f).c_str(),
                  hil::replay::DescribeCommand(f).c_str());
    } else {
      std::printf("  %s: no Command\n", who);
    }
  };
  side("recorded", d.recorded, d.recorded_frame);
  side("replayed", d.replayed, d.replayed_frame);
}

void PrintSummary(const char* who, const ReplayReport& r) {
  std::printf("%s%" PRIu64 " Commands replayed, %" PRIu64 " identical, first difference: ", who,
              r.commands_replayed, r.identical);
  if (r.first_difference) {
    std::printf("period %u\n", r.first_difference->period);
  } else {
    std::printf("none\n");
  }
}

void PrintReport(const Input& in, const ReplayReport& r, double wall_s) {
  const hil::replay::CandumpLog& log = in.log;
  std::printf("hil-replay: %s: %s (%s, %s), node %d, lockstep at %.6g Hz (start at line %zu)\n",
              log.file.c_str(), in.c.name.c_str(), hil::control::ToString(in.c.kind),
              hil::host::ToString(in.scalar), in.c.run.node_id, in.rate_hz, r.start_line);
  std::printf("hil-replay: %" PRIu64 " States fed, %" PRIu64 " Commands recorded; skipped %" PRIu64
              " frames of other ids or nodes, %" PRIu64 " extended/remote/FD, %" PRIu64
              " after the run ended; %" PRIu64 " invalid\n",
              r.states, r.commands_recorded, r.skipped, log.extended + log.remote + log.fd,
              r.after_stop, r.invalid_count);
  for (const hil::replay::InvalidFrame& f : r.invalid) {
    std::printf("  %s:%zu: %s frame not used: %s\n", log.file.c_str(), f.line, f.message.c_str(),
                f.reason.c_str());
  }
  if (r.e2e_fault) {
    std::printf(
        "hil-replay: conflicting States under one counter: the firmware ended its run "
        "there (E2E error), and so does the replay\n");
  }
  if (r.first_difference) PrintDifference(r, 1.0 / in.rate_hz);
  std::printf("hil-replay: replayed in %.3f s (%.0f Commands/s)\n", wall_s,
              wall_s > 0 ? static_cast<double>(r.commands_replayed) / wall_s : 0.0);
  PrintSummary("", r);
}

hil::app::ControlTaskConfig TaskConfig(const Input& in) {
  hil::app::ControlTaskConfig tc;
  tc.law = hil::config::LawConfigFor(in.c, 1.0 / in.rate_hz);
  tc.node_id = static_cast<uint8_t>(in.c.run.node_id);
  tc.max_counter_gap = static_cast<uint8_t>(in.c.e2e.max_counter_gap);
  tc.expected_start = hil::protocol::RunCommand::kStartLockstep;
  tc.expected_period_ns = static_cast<uint32_t>(std::llround(1e9 / in.rate_hz));
  return tc;
}

// The same batches on the STM32 replay image; its own summary line last.
ExitCode RunSil(const Args& a, const Input& in, const ReplayReport& host) {
  const hil::replay::Batches batches =
      hil::replay::LockstepBatches(in.log, static_cast<uint8_t>(in.c.run.node_id));
  const auto run = hil::replay::RunSilImage(a.run_qemu, a.sil, batches);
  if (!run) {
    hil::host::PrintError("hil-replay", run.error.Message());
    return ExitCode::kBadInput;
  }
  // The image's scalar name begins with hil-firmware's ("fixed-q16": fixed).
  if (run->scenario != in.c.name || run->scalar.rfind(hil::host::ToString(in.scalar), 0) != 0) {
    hil::host::PrintError("hil-replay", a.sil + ": built for " + run->scenario + " (" +
                                            run->scalar + "), the record's firmware ran " +
                                            in.c.name + " (" + hil::host::ToString(in.scalar) +
                                            "): HIL_PIL_SCENARIO of the mcu tree, --scalar");
    return ExitCode::kBadInput;
  }
  const ReplayReport r = hil::replay::CompareAnswers(batches, run->answers, host.start_ns);
  std::printf("hil-replay: SIL image %s (%s, %s) under QEMU: %.2f s\n", a.sil.c_str(),
              run->scenario.c_str(), run->scalar.c_str(), run->wall_s);
  if (r.first_difference) PrintDifference(r, 1.0 / in.rate_hz);
  PrintSummary("SIL: ", r);
  const bool same = r.differences == 0 && r.commands_replayed > 0;
  return same && host.differences == 0 ? ExitCode::kOk : ExitCode::kIoError;
}

ExitCode Run(const Args& a, const Input& in) {
  hil::replay::ReplaySetup setup;
  setup.task = TaskConfig(in);
  const auto began = std::chrono::steady_clock::now();
  const ReplayReport r = hil::host::WithScalar(in.scalar, [&](auto tag) {
    using S = typename decltype(tag)::type;
    return hil::replay::Replay<S>(in.log, setup);
  });
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  if (const std::string bad = Unusable(in, r, setup.task.expected_period_ns); !bad.empty()) {
    const char* sep = bad[0] >= '0' && bad[0] <= '9' ? ":" : ": ";  // FILE:LINE: reason
    hil::host::PrintError("hil-replay", in.log.file + sep + bad);
    return ExitCode::kBadInput;
  }
  PrintReport(in, r, wall_s);
  if (!a.sil.empty()) return RunSil(a, in, r);
  const bool same = r.differences == 0 && r.commands_replayed > 0 && !r.e2e_fault;
  return same ? ExitCode::kOk : ExitCode::kIoError;  // 1: a difference (kExitCodes)
}

constexpr const char* kExitCodes =
    "Exit codes: 0 every Command replayed is bit-identical to the recorded one; 1 a difference\n"
    "(a Command that differs, one the record has and the task did not send or the other way\n"
    "round, or conflicting States that ended the firmware's run); 2 bad input: bad arguments,\n"
    "an unreadable log or a line that is not a candump -L frame (FILE:LINE: reason), scenario\n"
    "errors (file, key, reason), no State frame of the node, a record that misses Commands\n"
    "(FILE:LINE: the counter jump), no lockstep start the firmware\n"
    "takes (a real-time record, another rate), a --sil image that fails or was built for\n"
    "another scenario or scalar. With --sil the last line is the image's summary, and exit 0\n"
    "needs both replays identical.";

constexpr hil::host::Program<Args> kProgram{
    "hil-replay",
    "hil-replay: a recorded bus log's States fed to the firmware's control task, its Commands "
    "diffed against the recorded ones bit for bit",
    kExitCodes,
    DefineFlags,
    nullptr,
    "usage: hil-replay RECORD [--scenario FILE] [--scalar double|float|fixed] [--rate HZ] "
    "[--node N] [--compensation off|fixed|measured] [--compensation-s L] [--sil IMAGE.elf]"};

}  // namespace

int main(int argc, char** argv) { return hil::host::ProcessMain(kProgram, argc, argv, Load, Run); }
