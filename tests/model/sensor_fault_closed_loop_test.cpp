// Each [fault.sensor] kind in hil-sim's closed loop (the firmware's own
// control task against the plant over the in-memory bus), from the example
// scenarios under scenarios/stimuli/: what the firmware detects, and within
// what latency, or — where it cannot — what happens instead.
//
// The firmware detects only a reading that is not available (NaN, a
// dropout): it answers that State from its safe state, u = 0, in the same
// period (latency 0: the Command for State k), and steps again on the next
// valid reading. A biased, drifting, noisy or stuck reading is finite and
// plausible: the firmware has no check that could tell, so the tests state
// the effect on the true error (the log keeps the truth) and on u.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

#include "hil_plant/sim/closed_loop.hpp"
#include "hil_plant/sim/scalar_dispatch.hpp"

namespace hil::plant {
namespace {

config::Scenario Load(const std::string& name) {
  auto l = config::LoadScenario(std::string(HIL_SOURCE_DIR) + "/scenarios/stimuli/" + name);
  EXPECT_TRUE(l) << l.error.Message();
  return l ? *l.value : config::Scenario{};
}

struct SimRun {
  RunMetrics metrics;
  RunLog log;
  bool ok = false;
};

void RunSim(const config::Scenario& s, SimRun& r) {
  r.ok = RunClosedLoop<double>(s, OptionsFrom(s.controller.run), r.metrics, &r.log);
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.log.rows().size(), 10000U);  // 10 s at 1 kHz, every period logged
}

double ErrorOf(const LogRow& row) { return row.x_rad - row.x_d_rad; }

bool SameLog(const SimRun& a, const SimRun& b) {
  return a.log.rows().size() == b.log.rows().size() &&
         std::memcmp(a.log.rows().data(), b.log.rows().data(),
                     a.log.rows().size() * sizeof(LogRow)) == 0;
}

// Bias 0.05 rad from 5 s: the loop tracks the biased reading, so the truth
// settles 0.05 rad below the reference, within 0.2 s, and stays there; the
// firmware never leaves its law (no u = 0 period).
TEST(SensorFaultClosedLoop, BiasIsNotDetectableTheDriveSettlesOffByIt) {
  SimRun r;
  RunSim(Load("sensor_bias.toml"), r);
  for (const LogRow& row : r.log.rows()) {
    if (row.t_s >= 4.5 && row.t_s < 5.0) {
      ASSERT_LT(std::fabs(ErrorOf(row)), 5e-3) << row.t_s;
    }
    if (row.t_s >= 5.2) {
      ASSERT_NEAR(ErrorOf(row), -0.05, 0.005) << row.t_s;
    }
    if (row.t_s >= 5.0) {
      ASSERT_NE(row.u_Nm, 0.0) << "never the safe answer: " << row.t_s;
    }
  }
  EXPECT_EQ(r.metrics.Summary().sensor_fault_periods.bias, 5000U);
}

// Drift 0.02 rad/s from 5 s: the true error follows −drift·(t − 5) to
// within 3 mrad from the onset on (0.1 rad at the end): it grows unbounded.
TEST(SensorFaultClosedLoop, DriftIsNotDetectableTheErrorGrowsWithIt) {
  SimRun r;
  RunSim(Load("sensor_drift.toml"), r);
  for (const LogRow& row : r.log.rows()) {
    if (row.t_s >= 5.0) {
      ASSERT_NEAR(ErrorOf(row), -0.02 * (row.t_s - 5.0), 3e-3) << row.t_s;
    }
  }
  EXPECT_NEAR(ErrorOf(r.log.rows().back()), -0.1, 3e-3);
  EXPECT_EQ(r.metrics.Summary().sensor_fault_periods.bias, 5000U);
}

// Gaussian noise σ = 5 mrad from 5 s: not detectable; it reaches the
// command (u's standard deviation over 100x the clean run's), while the
// plant filters it (true RMS error within 2x). Seeded: the run repeats bit
// for bit, another seed gives another run.
TEST(SensorFaultClosedLoop, NoiseReachesTheCommandAndRepeatsForItsSeed) {
  const config::Scenario noisy = Load("sensor_noise.toml");
  config::Scenario clean = noisy, reseeded = noisy;
  clean.plant.sensor = model::SensorFaultConfig{};
  reseeded.plant.sensor.seed = noisy.plant.sensor.seed + 1;
  SimRun a, b, c, other;
  RunSim(noisy, a);
  RunSim(noisy, b);
  RunSim(clean, c);
  RunSim(reseeded, other);
  EXPECT_TRUE(SameLog(a, b)) << "same seed: bit for bit";
  EXPECT_FALSE(SameLog(a, other)) << "another seed: another run";
  auto u_sd_after_5s = [](const SimRun& r) {
    double n = 0, sum = 0, sum_sq = 0;
    for (const LogRow& row : r.log.rows()) {
      if (row.t_s < 5.0) continue;
      EXPECT_NE(row.u_Nm, 0.0) << row.t_s;
      n += 1;
      sum += row.u_Nm;
      sum_sq += row.u_Nm * row.u_Nm;
    }
    return std::sqrt(sum_sq / n - (sum / n) * (sum / n));
  };
  EXPECT_GT(u_sd_after_5s(a), 100 * u_sd_after_5s(c));
  const auto ma = a.metrics.Summary(), mc = c.metrics.Summary();
  ASSERT_TRUE(ma.rms_error_after_5s_rad && mc.rms_error_after_5s_rad);
  EXPECT_LT(*ma.rms_error_after_5s_rad, 2 * *mc.rms_error_after_5s_rad);
  EXPECT_EQ(ma.sensor_fault_periods.noise, 5000U);
}

// Dropouts (blocks of 10 periods at a share of 5 % from 5 s to 8 s): every
// dropout period is answered with u = 0 from the safe state in that same
// period (latency 0 periods), no other period of the window is; the count in
// metrics.json is those periods; the drive is back on the reference (within
// 1 mrad) a second after the window.
TEST(SensorFaultClosedLoop, DropoutsAreDetectedInTheirPeriodAndRecovered) {
  const config::Scenario s = Load("sensor_dropout.toml");
  SimRun r;
  RunSim(s, r);
  uint64_t dropped = 0;
  for (std::size_t k = 0; k < r.log.rows().size(); ++k) {
    const LogRow& row = r.log.rows()[k];
    const bool dropout = model::SensorDropoutAt(s.plant.sensor, k, row.t_s);
    dropped += dropout;
    if (row.t_s >= 5.0) {
      ASSERT_EQ(row.u_Nm == 0.0, dropout) << row.t_s;
    }
    if (row.t_s >= 9.0) {
      ASSERT_LT(std::fabs(ErrorOf(row)), 1e-3) << row.t_s;
    }
    ASSERT_TRUE(std::isfinite(row.x_rad)) << "the log keeps the truth";
  }
  EXPECT_GT(dropped, 100U);
  EXPECT_EQ(r.metrics.Summary().sensor_fault_periods.dropout, dropped);
}

// The reading stuck for 0.2 s at 5 s while the reference ramps: finite and
// plausible, so not detected (no u = 0); the law sees a growing error and
// pushes, the true error passes 0.05 rad within 0.11 s and peaks above
// 0.3 rad; after the window it recovers (below 1 mrad from 8 s to the
// ramp's end at 9 s).
TEST(SensorFaultClosedLoop, StuckReadingIsNotDetectableTheErrorGrowsThenRecovers) {
  SimRun r;
  RunSim(Load("sensor_stuck.toml"), r);
  double first_over_s = -1, peak = 0;
  for (const LogRow& row : r.log.rows()) {
    if (row.t_s < 5.0) continue;
    ASSERT_NE(row.u_Nm, 0.0) << row.t_s;
    const double e = std::fabs(ErrorOf(row));
    if (first_over_s < 0 && e > 0.05) first_over_s = row.t_s;
    if (row.t_s < 5.5) peak = std::fmax(peak, e);
    if (row.t_s >= 8.0 && row.t_s < 9.0) {  // until the ramp's own end
      ASSERT_LT(e, 1e-3) << row.t_s;
    }
  }
  EXPECT_GE(first_over_s, 5.0);
  EXPECT_LT(first_over_s, 5.11);
  EXPECT_GT(peak, 0.3);
  EXPECT_EQ(r.metrics.Summary().sensor_fault_periods.stuck, 200U);
}

// Every example under scenarios/stimuli/ runs in hil-sim's loop with the
// law in double, float and fixed point; the reference shapes (no sensor
// fault) are tracked within 10 mrad after 5 s.
TEST(StimulusScenarios, EveryExampleRunsInEachScalarAndShapesAreTracked) {
  namespace fs = std::filesystem;
  int files = 0;
  for (const auto& e : fs::directory_iterator(fs::path(HIL_SOURCE_DIR) / "scenarios/stimuli")) {
    if (e.path().extension() != ".toml") continue;
    const config::Scenario s = Load(e.path().filename().string());
    ++files;
    for (host::ScalarKind k :
         {host::ScalarKind::kDouble, host::ScalarKind::kFloat, host::ScalarKind::kFixed}) {
      RunMetrics m;
      ASSERT_TRUE(RunWithScalar(k, s, OptionsFrom(s.controller.run), m, nullptr, {}))
          << e.path() << " " << host::ToString(k);
      const MetricsSummary sum = m.Summary();
      ASSERT_TRUE(sum.max_abs_error_after_5s_rad) << e.path();
      EXPECT_TRUE(std::isfinite(*sum.max_abs_error_after_5s_rad)) << e.path();
      if (!s.plant.sensor.active()) {
        EXPECT_LT(*sum.max_abs_error_after_5s_rad, 0.01) << e.path() << " " << host::ToString(k);
      }
    }
  }
  EXPECT_GE(files, 11);
}

}  // namespace
}  // namespace hil::plant
