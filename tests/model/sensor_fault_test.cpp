// The plant's sensor fault stage ([fault.sensor]) on the emulator alone:
// each kind's effect on the reading (bias and drift, seeded noise, dropouts,
// stuck), the truth untouched, the per-kind period counts as metrics.json
// reports them, and the seeded kinds' repeatability (same seed: the same
// readings, whatever else the run does; another seed: others).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hil_plant/emulator/plant_emulator.hpp"
#include "hil_plant/emulator/run_metrics.hpp"
#include "tests/support/paper_configs.hpp"

namespace hil::plant {
namespace {

PlantEmulatorConfig ConfigWith(const model::SensorFaultConfig& sensor) {
  PlantEmulatorConfig c;
  c.params = testing::Example2Plant();
  c.initial = {0.4, 0.0};
  c.period_s = 1e-3;
  c.sensor = sensor;
  return c;
}

struct Reading {
  model::PlantState truth, sensed;
  uint8_t bits;
};

// n periods with u = 0: each period's truth, reading and fault bits; the
// counts into `metrics`.
std::vector<Reading> RunPeriods(const model::SensorFaultConfig& sensor, int n,
                                RunMetrics* metrics) {
  PlantEmulator e(ConfigWith(sensor));
  std::vector<Reading> out;
  for (int k = 0; k < n; ++k) {
    const model::PlantState sensed = e.SensedState();
    (void)e.SensedState();  // a re-send of the same State: counted once
    const model::PlantState truth = e.state();
    const PeriodRecord rec = e.AdvancePeriod();
    if (metrics) AddPeriod(*metrics, rec, 0.0, 0.0);
    out.push_back({truth, sensed, rec.sensor_faults});
  }
  return out;
}

TEST(SensorFaultStage, BiasAndDriftOffsetThePositionInTheirWindowOnly) {
  model::SensorFaultConfig f;
  f.bias_rad = 0.05;
  f.drift_rad_s = 0.2;
  f.bias_from_s = 0.0995;  // half a period off the instants: no rounding at the ends
  f.bias_s = 0.2;
  RunMetrics m;
  const auto r = RunPeriods(f, 500, &m);
  for (int k = 0; k < 500; ++k) {
    const double t = k * 1e-3;
    const bool on = k >= 100 && k < 300;
    const double expected = on ? 0.05 + 0.2 * (t - 0.0995) : 0.0;
    ASSERT_NEAR(r[k].sensed.position_rad - r[k].truth.position_rad, expected, 1e-12) << k;
    ASSERT_EQ(r[k].sensed.velocity_rad_s, r[k].truth.velocity_rad_s) << "velocity is the truth";
    ASSERT_EQ(r[k].bits, on ? model::kSensorBias : 0) << k;
  }
  EXPECT_EQ(m.Summary().sensor_fault_periods.bias, 200U);
  EXPECT_EQ(m.Summary().sensor_fault_periods.noise, 0U);
}

TEST(SensorFaultStage, BiasWithoutMagnitudeIsOff) {
  model::SensorFaultConfig f;
  f.bias_from_s = 0.0;  // window of the whole run, but no bias, no drift
  EXPECT_FALSE(f.active());
  RunMetrics m;
  const auto r = RunPeriods(f, 50, &m);
  for (const auto& x : r) ASSERT_EQ(x.sensed.position_rad, x.truth.position_rad);
  EXPECT_EQ(m.Summary().sensor_fault_periods.bias, 0U);
}

// Mean and standard deviation of the reading's error.
void ExpectNoiseOf(model::NoiseShape shape, double sigma) {
  model::SensorFaultConfig f;
  f.noise_rad = sigma;
  f.noise_shape = shape;
  f.seed = 42;
  RunMetrics m;
  const int n = 20000;
  const auto r = RunPeriods(f, n, &m);
  double sum = 0, sum_sq = 0, peak = 0;
  for (const auto& x : r) {
    const double e = x.sensed.position_rad - x.truth.position_rad;
    sum += e;
    sum_sq += e * e;
    peak = std::fmax(peak, std::fabs(e));
    ASSERT_EQ(x.sensed.velocity_rad_s, x.truth.velocity_rad_s);
    ASSERT_EQ(x.bits, model::kSensorNoise);
  }
  const double mean = sum / n, sd = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * sigma / std::sqrt(n));
  EXPECT_NEAR(sd, sigma, 0.03 * sigma);
  if (shape == model::NoiseShape::kUniform) {
    EXPECT_LE(peak, std::sqrt(3.0) * sigma);
    EXPECT_GT(peak, 0.99 * std::sqrt(3.0) * sigma);
  } else {
    EXPECT_GT(peak, 3.0 * sigma) << "Gaussian tails";
  }
  EXPECT_EQ(m.Summary().sensor_fault_periods.noise, static_cast<uint64_t>(n));
}

TEST(SensorFaultStage, GaussianNoiseHasItsSigma) {
  ExpectNoiseOf(model::NoiseShape::kGaussian, 0.01);
}
TEST(SensorFaultStage, UniformNoiseHasItsSigmaAndBound) {
  ExpectNoiseOf(model::NoiseShape::kUniform, 0.02);
}

// The draw of period k depends on (seed, k) only: the same seed repeats it
// bit for bit even when the plant moves differently; another seed does not.
TEST(SensorFaultStage, NoiseAndDropoutsRepeatForTheirSeedOnly) {
  model::SensorFaultConfig f;
  f.noise_rad = 0.01;
  f.dropout_share = 0.1;
  f.dropout_periods = 4;
  f.seed = 7;
  auto errors = [](const model::SensorFaultConfig& c, double x0) {
    PlantEmulatorConfig pc = ConfigWith(c);
    pc.initial.position_rad = x0;
    PlantEmulator e(pc);
    std::vector<double> out;
    for (int k = 0; k < 2000; ++k) {
      out.push_back(e.SensedState().position_rad - e.state().position_rad);
      (void)e.AdvancePeriod();
    }
    return out;
  };
  const auto a = errors(f, 0.4), b = errors(f, 0.4), moved = errors(f, -1.0);
  model::SensorFaultConfig other = f;
  other.seed = 8;
  const auto c = errors(other, 0.4);
  int nan_a = 0, same_moved = 0, differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const bool na = std::isnan(a[k]);
    nan_a += na;
    ASSERT_EQ(na, std::isnan(b[k]));
    if (!na) {
      ASSERT_EQ(a[k], b[k]) << "same seed, same run: bit for bit";
    }
    ASSERT_EQ(na, std::isnan(moved[k])) << "dropouts do not depend on the plant";
    if (!na) same_moved += std::fabs(a[k] - moved[k]) < 1e-12;
    differ += na != std::isnan(c[k]) || (!na && a[k] != c[k]);
  }
  EXPECT_EQ(same_moved, static_cast<int>(a.size()) - nan_a) << "noise does not depend on it";
  EXPECT_GT(nan_a, 0);
  EXPECT_GT(differ, 1900) << "another seed, other draws";
}

TEST(SensorFaultStage, DropoutsComeInBlocksAtTheirShare) {
  model::SensorFaultConfig f;
  f.dropout_share = 0.25;
  f.dropout_periods = 5;
  f.dropout_from_s = 0.9995;
  f.dropout_s = 20.0;
  RunMetrics m;
  const int n = 25000;
  const auto r = RunPeriods(f, n, &m);
  int dropped = 0;
  for (int k = 0; k < n; ++k) {
    const bool nan = std::isnan(r[k].sensed.position_rad);
    ASSERT_EQ(nan, std::isnan(r[k].sensed.velocity_rad_s));
    ASSERT_EQ(nan, r[k].bits == model::kSensorDropout);
    if (k < 1000 || k >= 21000) {
      ASSERT_FALSE(nan) << "outside the window: " << k;
    }
    if (nan && k % 5 != 0) {
      ASSERT_TRUE(std::isnan(r[k - 1].sensed.position_rad)) << "block";
    }
    ASSERT_TRUE(std::isfinite(r[k].truth.position_rad));
    dropped += nan;
  }
  EXPECT_NEAR(dropped / 20000.0, 0.25, 0.03);
  EXPECT_EQ(m.Summary().sensor_fault_periods.dropout, static_cast<uint64_t>(dropped));
}

TEST(SensorFaultStage, StuckSpikeAndNanAreCountedPerKind) {
  model::SensorFaultConfig f;
  f.stuck_from_s = 0.0495;
  f.stuck_s = 0.03;
  f.spike_at_s = 0.1995;
  f.spike_rad = 0.5;
  f.nan_from_s = 0.2995;
  f.nan_s = 0.01;
  f.bias_rad = 0.01;
  f.bias_from_s = 0.0595;
  f.bias_s = 0.01;
  RunMetrics m;
  const auto r = RunPeriods(f, 400, &m);
  for (int k = 50; k < 80; ++k) {
    ASSERT_EQ(r[k].sensed.velocity_rad_s, r[50].truth.velocity_rad_s) << "frozen at onset";
  }
  EXPECT_NE(r[79].truth.position_rad, r[50].truth.position_rad) << "while the plant moves";
  EXPECT_EQ(r[65].bits, model::kSensorStuck | model::kSensorBias) << "two kinds, both counted";
  EXPECT_NEAR(r[65].sensed.position_rad, r[50].truth.position_rad + 0.01, 1e-12);
  const SensorFaultPeriods c = m.Summary().sensor_fault_periods;
  EXPECT_EQ(c.stuck, 30U);
  EXPECT_EQ(c.bias, 10U);
  EXPECT_EQ(c.spike, 1U);
  EXPECT_EQ(c.nan, 10U);
  EXPECT_EQ(c.noise + c.dropout, 0U);
}

TEST(SensorFaultStage, HealthySensorReportsTheTruthAndCountsNothing) {
  RunMetrics m;
  const auto r = RunPeriods(model::SensorFaultConfig{}, 100, &m);
  for (const auto& x : r) {
    ASSERT_EQ(x.sensed.position_rad, x.truth.position_rad);
    ASSERT_EQ(x.bits, 0);
  }
  const SensorFaultPeriods c = m.Summary().sensor_fault_periods;
  EXPECT_EQ(c.stuck + c.spike + c.nan + c.bias + c.noise + c.dropout, 0U);
}

}  // namespace
}  // namespace hil::plant
