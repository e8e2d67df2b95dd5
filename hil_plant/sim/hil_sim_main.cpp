// hil-sim: the closed loop (firmware control law + plant emulator) in one
// process, through the bus's quantization. The offline reference for the CAN
// bench.
//
//   hil-sim SCENARIO.toml --out DIR [--rate HZ] [--latency S] [--duration S]
//           [--log-rate HZ] [--scalar double|float|fixed] [--quiet]
//   hil-sim SCENARIO.toml --check [--rate HZ] [--latency S]
//   hil-sim SCENARIO.toml --sweep --rates HZ,HZ,... --latencies S,S,... --out DIR
//
// Exit codes: 0 ok, 2 bad arguments or scenario (nothing written), 1 I/O error.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "hil_plant/sim/closed_loop.hpp"
#include "hil_plant/core/run_output.hpp"
#include "hil_plant/sim/scalar_dispatch.hpp"

namespace {

using hil::plant::MetricsSummary;

void Usage() {
  std::fprintf(stderr,
               "usage: hil-sim SCENARIO.toml --out DIR [--rate HZ] [--latency S] [--duration S]\n"
               "               [--log-rate HZ] [--scalar double|float|fixed] [--quiet]\n"
               "       hil-sim SCENARIO.toml --check [--rate HZ] [--latency S]\n"
               "       hil-sim SCENARIO.toml --sweep --rates HZ,... --latencies S,... --out DIR\n");
}

struct Args {
  std::string scenario, out, scalar = "double";
  double rate = 0, latency = -1, duration = 0, log_rate = 0;
  bool check = false, sweep = false, quiet = false;
  std::vector<double> rates, latencies;
};

bool ParseNumber(const char* flag, const char* text, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(out >= 0.0)) {
    std::fprintf(stderr, "hil-sim: %s: not a non-negative number: '%s'\n", flag, text);
    return false;
  }
  return true;
}

bool ParseList(const char* flag, const char* text, std::vector<double>& out) {
  std::string s(text);
  std::size_t pos = 0;
  while (pos <= s.size()) {
    const std::size_t comma = s.find(',', pos);
    const std::string item = s.substr(pos, comma == std::string::npos ? std::string::npos
                                                                       : comma - pos);
    double v = 0;
    if (!ParseNumber(flag, item.c_str(), v)) return false;
    out.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return !out.empty();
}

bool Parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    auto value = [&](double& dst) {
      return i + 1 < argc && ParseNumber(argv[i], argv[i + 1], dst) && (++i, true);
    };
    if (f == "--out" && i + 1 < argc) {
      a.out = argv[++i];
    } else if (f == "--rate") {
      if (!value(a.rate) || a.rate <= 0) return false;
    } else if (f == "--latency") {
      if (!value(a.latency)) return false;
    } else if (f == "--duration") {
      if (!value(a.duration) || a.duration <= 0) return false;
    } else if (f == "--log-rate") {
      if (!value(a.log_rate) || a.log_rate <= 0) return false;
    } else if (f == "--scalar" && i + 1 < argc) {
      a.scalar = argv[++i];
    } else if (f == "--rates" && i + 1 < argc) {
      if (!ParseList("--rates", argv[++i], a.rates)) return false;
    } else if (f == "--latencies" && i + 1 < argc) {
      if (!ParseList("--latencies", argv[++i], a.latencies)) return false;
    } else if (f == "--check") {
      a.check = true;
    } else if (f == "--sweep") {
      a.sweep = true;
    } else if (f == "--quiet") {
      a.quiet = true;
    } else if (f == "--help" || f == "-h") {
      return false;
    } else if (!f.empty() && f[0] != '-' && a.scenario.empty()) {
      a.scenario = f;
    } else {
      std::fprintf(stderr, "hil-sim: unknown or incomplete argument '%s'\n", f.c_str());
      return false;
    }
  }
  if (a.scenario.empty()) return false;
  if (!a.check && a.out.empty()) {
    std::fprintf(stderr, "hil-sim: --out DIR is required\n");
    return false;
  }
  if (a.sweep && (a.rates.empty() || a.latencies.empty())) {
    std::fprintf(stderr, "hil-sim: --sweep needs --rates and --latencies\n");
    return false;
  }
  if (!hil::plant::IsKnownScalar(a.scalar)) {
    std::fprintf(stderr, "hil-sim: --scalar must be double, float or fixed\n");
    return false;
  }
  return true;
}

// Progress on stderr, at most once a second, only for runs longer than ~2 s.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), start_(Clock::now()), last_(start_) {}
  void operator()(uint64_t k, uint64_t n) {
    if (quiet_) return;
    const auto now = Clock::now();
    if (k < n && now - last_ < std::chrono::seconds(1)) return;
    if (k == n && !shown_) return;
    if (now - start_ < std::chrono::seconds(2) && k < n) return;
    last_ = now;
    shown_ = true;
    std::fprintf(stderr, "\rhil-sim: %5.1f %% (%llu / %llu periods)%s", 100.0 * k / n,
                 static_cast<unsigned long long>(k), static_cast<unsigned long long>(n),
                 k == n ? "\n" : "");
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  bool shown_ = false;
  Clock::time_point start_, last_;
};

int RunSweep(const hil::config::Scenario& s, const Args& a) {
  std::string rows = "rate_hz,latency_s,rms_error_after_5s_rad,peak_abs_tau_Nm,saturated_fraction\n";
  std::printf("%10s %12s %14s %12s %10s %s\n", "rate_hz", "latency_ms", "rms_after_5s",
              "peak_tau", "sat_%", "design");
  for (double rate : a.rates) {
    for (double lat : a.latencies) {
      hil::plant::SimOptions opt = hil::plant::OptionsFrom(s.controller.run);
      opt.control_rate_hz = rate;
      opt.command_latency_s = lat;
      if (a.duration > 0) opt.duration_s = a.duration;
      hil::plant::RunMetrics metrics;
      hil::plant::RunWithScalar(a.scalar, s, opt, metrics, nullptr, {});
      const MetricsSummary m = metrics.Summary();
      const auto d = hil::control::CheckDesign(hil::plant::DesignInputsFor(s, rate, lat));
      char line[256];
      std::snprintf(line, sizeof line, "%.10g,%.10g,%.6e,%.6g,%.6g\n", rate, lat,
                    m.rms_error_after_5s_rad, m.peak_abs_tau_Nm, m.saturated_fraction);
      rows += line;
      std::printf("%10.0f %12.3f %14.3e %12.4g %10.2f %s\n", rate, lat * 1e3,
                  m.rms_error_after_5s_rad, m.peak_abs_tau_Nm, 100 * m.saturated_fraction,
                  d.sampling_ok ? "ok" : "warn");
    }
  }
  std::string err;
  const hil::host::Json j{{"scenario", s.controller.name},
                          {"T_Nm", s.plant.params.torque_limit_Nm}};
  if (!hil::host::MakeDirectory(a.out, &err) ||
      !hil::host::WriteTextFile(a.out + "/sweep.csv", rows.substr(0, rows.size() - 1), &err) ||
      !hil::host::WriteJsonFile(a.out + "/metrics.json", j, &err)) {
    std::fprintf(stderr, "hil-sim: %s\n", err.c_str());
    return 1;
  }
  std::printf("hil-sim: wrote %s/sweep.csv (plot: tools/plot --sweep %s)\n", a.out.c_str(),
              a.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!Parse(argc, argv, a)) {
    Usage();
    return 2;
  }
  auto loaded = hil::config::LoadScenario(a.scenario);
  if (!loaded) {
    std::fprintf(stderr, "hil-sim: %s\n", loaded.error.Message().c_str());
    return 2;
  }
  const hil::config::Scenario& s = *loaded.value;
  hil::plant::SimOptions opt = hil::plant::OptionsFrom(s.controller.run);
  if (a.rate > 0) opt.control_rate_hz = a.rate;
  if (a.latency >= 0) opt.command_latency_s = a.latency;
  if (a.duration > 0) opt.duration_s = a.duration;
  if (a.log_rate > 0) opt.log_rate_hz = a.log_rate;
  if (opt.log_rate_hz > opt.control_rate_hz) opt.log_rate_hz = opt.control_rate_hz;

  const bool spsd = s.controller.kind == hil::control::ControllerKind::kSpsd;
  if (spsd) {
    const auto d = hil::control::CheckDesign(
        hil::plant::DesignInputsFor(s, opt.control_rate_hz, opt.command_latency_s));
    if (!a.quiet || a.check) std::fputs(hil::plant::DesignText(d).c_str(), stdout);
  } else if (a.check) {
    std::printf("design: the checker covers SP-SD only (controller is %s)\n",
                hil::control::ToString(s.controller.kind));
  }
  if (a.check) return 0;
  if (a.sweep) return RunSweep(s, a);

  hil::plant::RunMetrics metrics;
  hil::plant::RunLog log;
  Progress progress(a.quiet);
  const auto t0 = std::chrono::steady_clock::now();
  hil::plant::RunWithScalar(a.scalar, s, opt, metrics, &log,
                            [&](uint64_t k, uint64_t n) { progress(k, n); });
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const MetricsSummary m = metrics.Summary();
  hil::plant::RunDescription run{"sim", a.scalar, opt.control_rate_hz, opt.command_latency_s,
                                 opt.duration_s};
  std::string err;
  if (!hil::plant::WriteRunDirectory(a.out, s, run, m, log, nullptr, &err)) {
    std::fprintf(stderr, "hil-sim: %s\n", err.c_str());
    return 1;
  }
  std::printf("hil-sim: %s (%s, %s) at %.0f Hz, latency %.3g ms, %.1f s simulated in %.2f s\n",
              s.controller.name.c_str(), hil::control::ToString(s.controller.kind),
              a.scalar.c_str(), opt.control_rate_hz, opt.command_latency_s * 1e3, opt.duration_s,
              wall_s);
  std::fputs(hil::plant::MetricsText(m, s.plant.params.torque_limit_Nm).c_str(), stdout);
  std::printf("hil-sim: wrote %s/log.csv, %s/metrics.json\n", a.out.c_str(), a.out.c_str());
  return 0;
}
