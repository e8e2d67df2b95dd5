// The header hil-scenario-header wrote at build time for HIL_SCENARIO_FILE
// compiles on the host, and what it makes is, field by field and bit for
// bit, what the host drivers make of the same file: LoadScenario, then
// config::LawConfigFor and plant::PlantConfigFor. One executable per
// scenario (each header defines the same names). A field added to a config
// must be added to the generator and to the comparisons here.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "common/config/law_config.hpp"
#include "hil_plant/run/run_plan.hpp"
#include "sil_scenario.hpp"  // generated into this test's binary directory

#ifndef HIL_SCENARIO_FILE
#error "HIL_SCENARIO_FILE must be defined by CMake"
#endif

namespace hil {
namespace {

namespace generated = sil_scenario;

static_assert(std::is_same_v<decltype(generated::kDurationS), const double>);
static_assert(std::is_same_v<decltype(generated::kControlRateHz), const double>);
static_assert(std::is_same_v<decltype(generated::kCommandLatencyS), const double>);
static_assert(std::is_same_v<decltype(generated::kMaxSubstepS), const double>);
static_assert(std::is_same_v<decltype(generated::kTorqueLimitNm), const double>);

std::uint64_t Bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Bit-exact (so 0.0 and -0.0 differ, and no tolerance hides a rounding).
void ExpectBits(double header, double host, const std::string& what) {
  EXPECT_EQ(Bits(header), Bits(host))
      << what << ": header " << std::hexfloat << header << ", host " << host;
}

void ExpectSame(const control::Saturation<double>& a, const control::Saturation<double>& b,
                const std::string& what) {
  EXPECT_EQ(a.shape, b.shape) << what;
  ExpectBits(a.bound, b.bound, what + ".bound");
  ExpectBits(a.knee, b.knee, what + ".knee");
}

void ExpectSame(const model::RestoringForce<double>& a, const model::RestoringForce<double>& b,
                const std::string& what) {
  EXPECT_EQ(a.shape, b.shape) << what;
  ExpectBits(a.x_scale_rad, b.x_scale_rad, what + ".x_scale_rad");
}

void ExpectSame(const control::Vec4<double>& a, const control::Vec4<double>& b,
                const std::string& what) {
  for (int j = 0; j < 4; ++j) ExpectBits(a(j), b(j), what + "(" + std::to_string(j) + ")");
}

void ExpectSame(const control::ControlLawConfig& a, const control::ControlLawConfig& b) {
  EXPECT_EQ(a.kind, b.kind);
  ExpectBits(a.spsd.k1, b.spsd.k1, "spsd.k1");
  ExpectBits(a.spsd.k2, b.spsd.k2, "spsd.k2");
  ExpectSame(a.spsd.sigma1, b.spsd.sigma1, "spsd.sigma1");
  ExpectSame(a.spsd.sigma2, b.spsd.sigma2, "spsd.sigma2");
  for (std::size_t j = 0; j < 4; ++j) {
    ExpectSame(a.spsd.sigma_a[j], b.spsd.sigma_a[j], "spsd.sigma_a[" + std::to_string(j) + "]");
  }
  ExpectSame(a.spsd.k_a, b.spsd.k_a, "spsd.k_a");
  ExpectBits(a.spsd.epsilon, b.spsd.epsilon, "spsd.epsilon");
  ExpectBits(a.spsd.beta, b.spsd.beta, "spsd.beta");
  ExpectSame(a.spsd.g, b.spsd.g, "spsd.g");
  ExpectSame(a.spsd.phi0, b.spsd.phi0, "spsd.phi0");

  ExpectBits(a.z00.k1, b.z00.k1, "z00.k1");
  ExpectBits(a.z00.k2, b.z00.k2, "z00.k2");
  ExpectBits(a.z00.k_a, b.z00.k_a, "z00.k_a");
  ExpectBits(a.z00.epsilon, b.z00.epsilon, "z00.epsilon");
  ExpectBits(a.z00.beta, b.z00.beta, "z00.beta");
  ExpectBits(a.z00.phi_max, b.z00.phi_max, "z00.phi_max");
  ExpectBits(a.z00.phi0, b.z00.phi0, "z00.phi0");

  ExpectBits(a.pd.k1, b.pd.k1, "pd.k1");
  ExpectBits(a.pd.k2, b.pd.k2, "pd.k2");
  ExpectSame(a.pd.sigma1, b.pd.sigma1, "pd.sigma1");
  ExpectSame(a.pd.sigma2, b.pd.sigma2, "pd.sigma2");
  ExpectSame(a.pd.theta_nominal, b.pd.theta_nominal, "pd.theta_nominal");
  ExpectBits(a.pd.beta, b.pd.beta, "pd.beta");
  ExpectSame(a.pd.g, b.pd.g, "pd.g");

  const auto& ra = a.reference;
  const auto& rb = b.reference;
  EXPECT_EQ(ra.shape, rb.shape);
  ExpectBits(ra.offset_rad, rb.offset_rad, "reference.offset_rad");
  ExpectBits(ra.amplitude_rad, rb.amplitude_rad, "reference.amplitude_rad");
  ExpectBits(ra.angular_frequency_rad_s, rb.angular_frequency_rad_s,
             "reference.angular_frequency_rad_s");
  ExpectBits(ra.phase_rad, rb.phase_rad, "reference.phase_rad");
  ExpectBits(ra.start_rad, rb.start_rad, "reference.start_rad");
  ExpectBits(ra.goal_rad, rb.goal_rad, "reference.goal_rad");
  ExpectBits(ra.t_start_s, rb.t_start_s, "reference.t_start_s");
  ExpectBits(ra.duration_s, rb.duration_s, "reference.duration_s");
  ExpectBits(ra.step_rad, rb.step_rad, "reference.step_rad");
  ExpectBits(ra.rate_rad_s, rb.rate_rad_s, "reference.rate_rad_s");
  ExpectBits(ra.t_end_s, rb.t_end_s, "reference.t_end_s");
  ExpectBits(ra.max_velocity_rad_s, rb.max_velocity_rad_s, "reference.max_velocity_rad_s");
  ExpectBits(ra.max_acceleration_rad_s2, rb.max_acceleration_rad_s2,
             "reference.max_acceleration_rad_s2");
  ExpectBits(ra.f0_hz, rb.f0_hz, "reference.f0_hz");
  ExpectBits(ra.f1_hz, rb.f1_hz, "reference.f1_hz");
  ExpectBits(a.period_s, b.period_s, "period_s");
}

void ExpectSame(const plant::PlantEmulatorConfig& a, const plant::PlantEmulatorConfig& b) {
  const auto& pa = a.params;
  const auto& pb = b.params;
  ExpectBits(pa.inertia_kg_m2, pb.inertia_kg_m2, "params.inertia_kg_m2");
  ExpectBits(pa.viscous_Nm_s_rad, pb.viscous_Nm_s_rad, "params.viscous_Nm_s_rad");
  ExpectBits(pa.coulomb_Nm, pb.coulomb_Nm, "params.coulomb_Nm");
  ExpectBits(pa.beta_s_rad, pb.beta_s_rad, "params.beta_s_rad");
  ExpectBits(pa.alpha_Nm, pb.alpha_Nm, "params.alpha_Nm");
  ExpectSame(pa.g, pb.g, "params.g");
  ExpectBits(pa.torque_limit_Nm, pb.torque_limit_Nm, "params.torque_limit_Nm");
  ExpectBits(a.initial.position_rad, b.initial.position_rad, "initial.position_rad");
  ExpectBits(a.initial.velocity_rad_s, b.initial.velocity_rad_s, "initial.velocity_rad_s");

  const model::FaultSchedule& sa = a.schedule;
  const model::FaultSchedule& sb = b.schedule;
  EXPECT_EQ(sa.Validate(), model::ScheduleError::kOk);
  EXPECT_EQ(sb.Validate(), model::ScheduleError::kOk);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) {
    const std::string what = "schedule[" + std::to_string(i) + "]";
    ExpectBits(sa.segment(i).start_s, sb.segment(i).start_s, what + ".start_s");
    ExpectBits(sa.segment(i).delta, sb.segment(i).delta, what + ".delta");
  }
  ExpectBits(sa.delta_min(), sb.delta_min(), "schedule.delta_min");
  ExpectBits(sa.min_dwell_s(), sb.min_dwell_s(), "schedule.min_dwell_s");
  ExpectBits(sa.max_jump(), sb.max_jump(), "schedule.max_jump");
  ExpectBits(a.period_s, b.period_s, "period_s");
  ExpectBits(a.max_substep_s, b.max_substep_s, "max_substep_s");
}

class GeneratedHeader : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto r = config::LoadScenario(HIL_SCENARIO_FILE);
    ASSERT_TRUE(r) << r.error.Message();
    scenario_ = *r.value;
  }
  config::Scenario scenario_;
};

TEST_F(GeneratedHeader, RunSettingsAreTheLoaders) {
  const config::RunSettings& run = scenario_.controller.run;
  EXPECT_EQ(std::string(generated::kName), scenario_.controller.name);
  ExpectBits(generated::kDurationS, run.duration_s, "kDurationS");
  ExpectBits(generated::kControlRateHz, run.control_rate_hz, "kControlRateHz");
  ExpectBits(generated::kCommandLatencyS, run.command_latency_s, "kCommandLatencyS");
  ExpectBits(generated::kMaxSubstepS, run.max_substep_s, "kMaxSubstepS");
  ExpectBits(generated::kTorqueLimitNm, scenario_.plant.params.torque_limit_Nm, "kTorqueLimitNm");
}

// At the scenario's own period and at another one (the images pass theirs in).
TEST_F(GeneratedHeader, LawConfigIsLawConfigFor) {
  for (const double period_s : {scenario_.controller.run.period_s(), 1.0 / 3000.0}) {
    SCOPED_TRACE(period_s);
    ExpectSame(generated::MakeLawConfig(period_s),
               config::LawConfigFor(scenario_.controller, period_s));
  }
}

TEST_F(GeneratedHeader, PlantConfigIsPlantConfigFor) {
  for (const double period_s : {scenario_.controller.run.period_s(), 1.0 / 3000.0}) {
    SCOPED_TRACE(period_s);
    ExpectSame(generated::MakePlantConfig(period_s), plant::PlantConfigFor(scenario_, period_s));
  }
}

}  // namespace
}  // namespace hil
