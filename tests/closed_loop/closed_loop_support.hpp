// Helpers for the closed-loop acceptance tests: load a paper scenario, run it
// in-process with hil-sim's engine (RunClosedLoop: control law + plant
// emulator through the bus quantization), read the reference CSVs of
// tests/data/reference/.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "hil_plant/sim/closed_loop.hpp"

#ifndef HIL_SOURCE_DIR
#error "HIL_SOURCE_DIR must be defined by CMake"
#endif
#ifndef HIL_REFERENCE_DIR
#error "HIL_REFERENCE_DIR must be defined by CMake (tests/data/reference)"
#endif

namespace hil::testing {

inline std::string ScenarioPath(const std::string& name) {
  return std::string(HIL_SOURCE_DIR) + "/scenarios/paper/" + name + ".toml";
}

inline config::Scenario Load(const std::string& name) {
  auto r = config::LoadScenario(ScenarioPath(name));
  if (!r) {
    ADD_FAILURE() << r.error.Message();
    return config::Scenario{};
  }
  return *r.value;
}

// The figures of a full-length run, every window non-empty (a missing
// figure is a test failure and reads NaN here).
struct Figures {
  uint64_t periods = 0;
  double rms_error_rad, rms_error_after_5s_rad, max_abs_error_after_5s_rad;
  double peak_abs_u_Nm, peak_abs_tau_Nm, saturated_fraction, final_abs_error_rad;
  double mean_abs_u_healthy_Nm, mean_abs_u_faulty_Nm;
};

inline double Present(const plant::Figure& v, const char* what, bool required = true) {
  if (!v && required) ADD_FAILURE() << what << ": absent (its window holds no period)";
  return v.value_or(std::nan(""));
}

inline Figures FiguresOf(const plant::MetricsSummary& m) {
  Figures f;
  f.periods = m.periods;
  f.rms_error_rad = Present(m.rms_error_rad, "rms_error_rad");
  f.rms_error_after_5s_rad = Present(m.rms_error_after_5s_rad, "rms_error_after_5s_rad");
  f.max_abs_error_after_5s_rad =
      Present(m.max_abs_error_after_5s_rad, "max_abs_error_after_5s_rad");
  f.peak_abs_u_Nm = Present(m.peak_abs_u_Nm, "peak_abs_u_Nm");
  f.peak_abs_tau_Nm = Present(m.peak_abs_tau_Nm, "peak_abs_tau_Nm");
  f.saturated_fraction = Present(m.saturated_fraction, "saturated_fraction");
  f.final_abs_error_rad = Present(m.final_abs_error_rad, "final_abs_error_rad");
  f.mean_abs_u_healthy_Nm = Present(m.mean_abs_u_healthy_Nm, "mean_abs_u_healthy_Nm");
  // A scenario without a fault has no faulty window.
  f.mean_abs_u_faulty_Nm = Present(m.mean_abs_u_faulty_Nm, "mean_abs_u_faulty_Nm", false);
  return f;
}

struct RunResult {
  Figures m;
  plant::RunLog log;
};

// Runs `s` with the scenario's own settings, optionally overriding rate
// and latency (≤ 0: keep the scenario's).
template <typename S = double>
RunResult RunScenario(const config::Scenario& s, double rate_hz = 0, double latency_s = -1,
                      bool with_log = true) {
  plant::SimOptions opt = plant::OptionsFrom(s.controller.run);
  if (rate_hz > 0) opt.control_rate_hz = rate_hz;
  if (latency_s >= 0) opt.command_latency_s = latency_s;
  if (opt.log_rate_hz > opt.control_rate_hz) opt.log_rate_hz = opt.control_rate_hz;
  RunResult r;
  plant::RunMetrics metrics;
  EXPECT_TRUE(plant::RunClosedLoop<S>(s, opt, metrics, with_log ? &r.log : nullptr));
  r.m = FiguresOf(metrics.Summary());
  return r;
}

// The reference trajectories (t_s, x_rad, x_d_rad, x_err_rad, u_Nm, tau_Nm
// every 10 ms, continuous-time DOP853 integration; tests/data/reference/README.md).
struct ReferenceRow {
  double t, x, x_d, x_err, u, tau;
};

inline std::vector<ReferenceRow> ReadReference(const std::string& name) {
  const std::string path = std::string(HIL_REFERENCE_DIR) + "/" + name + ".csv";
  std::vector<ReferenceRow> rows;
  std::ifstream in(path);
  if (!in) {
    ADD_FAILURE() << "reference trajectory not found: " << path;
    return rows;
  }
  std::string line;
  std::getline(in, line);  // header
  if (line.rfind("t_s,x_rad,x_d_rad,x_err_rad,u_Nm,tau_Nm", 0) != 0) {
    ADD_FAILURE() << path << ": unexpected header '" << line << "'";
    return rows;
  }
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream ls(line);
    ReferenceRow r{};
    char comma = 0;
    ls >> r.t >> comma >> r.x >> comma >> r.x_d >> comma >> r.x_err >> comma >> r.u >> comma >>
        r.tau;
    if (!ls) {
      ADD_FAILURE() << path << ": bad row '" << line << "'";
      break;
    }
    rows.push_back(r);
  }
  return rows;
}

}  // namespace hil::testing
