// The plant: RK4's convergence order, and the emulator's period splitting
// (Δ switches and command arrivals inside a period), zero-order hold, the
// pending-command queue and the live Δ override.
#include <gtest/gtest.h>

#include <cmath>

#include "common/model/actuator_model.hpp"
#include "hil_plant/emulator/plant_emulator.hpp"
#include "tests/support/paper_configs.hpp"

namespace hil::plant {
namespace {

using model::IntegrateSegment;
using model::PlantParams;
using model::PlantState;

// m ẍ + f_v ẋ + α x = τ (f_c = 0, g linear): closed-form solution.
PlantParams Oscillator() {
  return PlantParams{1.0,  0.5, 0.0,
                     1.0,  4.0, model::RestoringForce<double>{model::RestoringShape::kLinear, 1.0},
                     100.0};
}

PlantState OscillatorExact(double tau, double t) {
  const double wn = 2.0, zeta = 0.5 / (2.0 * 1.0 * wn), xe = tau / 4.0;
  const double wd = wn * std::sqrt(1 - zeta * zeta), s = zeta * wn;
  const double a = -xe, b = s * a / wd;  // x(0) = 0, ẋ(0) = 0
  const double e = std::exp(-s * t), c = std::cos(wd * t), sn = std::sin(wd * t);
  return {xe + e * (a * c + b * sn), e * (-s * (a * c + b * sn) + (-a * wd * sn + b * wd * c))};
}

double Err(const PlantState& a, const PlantState& b) {
  return std::hypot(a.position_rad - b.position_rad, a.velocity_rad_s - b.velocity_rad_s);
}

// Example 1's plant from rest with tau_Nm held over `periods` periods of 1 ms,
// integrated as the emulator does (RK4 steps of at most 0.25 ms).
PlantState HeldFromRest(double tau_Nm, int periods) {
  const PlantParams p = hil::testing::Example1Plant();
  PlantState s{0, 0};
  for (int k = 0; k < periods; ++k) s = IntegrateSegment(p, s, tau_Nm, 1e-3, 2.5e-4);
  return s;
}

TEST(Rk4, MatchesClosedFormAndConvergesWithFourthOrder) {
  const PlantParams p = Oscillator();
  const double t = 2.0, tau = 1.0;
  const PlantState exact = OscillatorExact(tau, t);
  double prev = 0.0;
  for (double h : {0.04, 0.02, 0.01, 0.005}) {
    const double e = Err(IntegrateSegment(p, {0, 0}, tau, t, h), exact);
    if (prev > 0.0) {
      const double ratio = prev / e;
      EXPECT_GT(ratio, 14.0) << "h=" << h;
      EXPECT_LT(ratio, 18.0) << "h=" << h;
    }
    prev = e;
  }
  EXPECT_LT(prev, 1e-8);
}

TEST(Rk4, ConvergesWithFourthOrderOnNonlinearPendulum) {
  // Example 2's plant (tanh friction, sin restoring force): reference from a
  // much finer step.
  const PlantParams p = hil::testing::Example2Plant();
  const PlantState s0{0.3, -1.0};
  const double t = 1.0, tau = 2.0;
  const PlantState ref = IntegrateSegment(p, s0, tau, t, 1e-5);
  const double e1 = Err(IntegrateSegment(p, s0, tau, t, 0.02), ref);
  const double e2 = Err(IntegrateSegment(p, s0, tau, t, 0.01), ref);
  const double e3 = Err(IntegrateSegment(p, s0, tau, t, 0.005), ref);
  EXPECT_NEAR(e1 / e2, 16.0, 2.5);
  EXPECT_NEAR(e2 / e3, 16.0, 2.5);
}

TEST(IntegrateSegment, UsesEqualStepsNoLongerThanMaximum) {
  const PlantParams p = Oscillator();
  // 1 ms in steps ≤ 0.3 ms → 4 steps of 0.25 ms.
  PlantState by_hand{0.1, 0.2};
  for (int i = 0; i < 4; ++i) by_hand = model::Rk4Step(p, by_hand, 1.5, 0.25e-3);
  const PlantState seg = IntegrateSegment(p, {0.1, 0.2}, 1.5, 1e-3, 0.3e-3);
  EXPECT_DOUBLE_EQ(seg.position_rad, by_hand.position_rad);
  EXPECT_DOUBLE_EQ(seg.velocity_rad_s, by_hand.velocity_rad_s);
  // Zero or negative length: unchanged.
  const PlantState same = IntegrateSegment(p, {0.1, 0.2}, 1.5, 0.0, 1e-4);
  EXPECT_EQ(same.position_rad, 0.1);
}

TEST(ActuatorOutput, AppliesLossOfEffectivenessThenSaturation) {
  EXPECT_DOUBLE_EQ(model::ActuatorOutput(0.7, 10.0, 9.5), 7.0);
  EXPECT_DOUBLE_EQ(model::ActuatorOutput(1.0, 10.0, 9.5), 9.5);
  EXPECT_DOUBLE_EQ(model::ActuatorOutput(1.0, -20.0, 9.5), -9.5);
  EXPECT_DOUBLE_EQ(model::ActuatorOutput(0.5, 20.0, 12.0), 10.0);
  EXPECT_TRUE(model::IsSaturated(1.0, 9.5, 9.5));
  EXPECT_FALSE(model::IsSaturated(0.7, 13.0, 9.5));
  EXPECT_TRUE(model::IsSaturated(0.7, -14.0, 9.5));
}

PlantEmulatorConfig Config(const model::FaultSchedule& s, double period = 1e-3) {
  PlantEmulatorConfig c;
  c.params = hil::testing::Example1Plant();
  c.initial = {0.0, 0.0};
  c.schedule = s;
  c.period_s = period;
  c.max_substep_s = 2.5e-4;
  return c;
}

model::FaultSchedule SwitchAt(double t, double delta) {
  model::FaultSchedule s;
  EXPECT_TRUE(s.Add(0.0, 1.0));
  EXPECT_TRUE(s.Add(t, delta));
  s.set_delta_min(delta);
  return s;
}

TEST(PlantEmulator, SwitchesDeltaExactlyAtScheduleTimeInsidePeriod) {
  const double ts = 0.0104;  // inside period 10, [0.010, 0.011)
  PlantEmulator plant(Config(SwitchAt(ts, 0.7)));
  ASSERT_TRUE(plant.ScheduleCommand(5.0, 0.0));
  PeriodRecord rec{};
  for (int k = 0; k <= 10; ++k) rec = plant.AdvancePeriod();

  const PlantParams p = hil::testing::Example1Plant();
  PlantState s{0.0, 0.0};
  for (int k = 0; k < 10; ++k) s = IntegrateSegment(p, s, 5.0, 1e-3, 2.5e-4);
  const PlantState at_switch = IntegrateSegment(p, s, 5.0, ts - 10 * 1e-3, 2.5e-4);
  const PlantState by_hand = IntegrateSegment(p, at_switch, 3.5, 11 * 1e-3 - ts, 2.5e-4);
  EXPECT_DOUBLE_EQ(plant.state().position_rad, by_hand.position_rad);
  EXPECT_DOUBLE_EQ(plant.state().velocity_rad_s, by_hand.velocity_rad_s);
  // Switching at the period boundary instead would be measurably different.
  const PlantState unsplit = IntegrateSegment(p, s, 5.0, 1e-3, 2.5e-4);
  EXPECT_GT(std::fabs(unsplit.velocity_rad_s - by_hand.velocity_rad_s), 1e-3);
  // The record reports the last segment's Δ and τ.
  EXPECT_EQ(rec.step, 10U);
  EXPECT_DOUBLE_EQ(rec.t_s, 0.01);
  EXPECT_EQ(rec.delta, 0.7);
  EXPECT_DOUBLE_EQ(rec.tau_Nm, 3.5);
  EXPECT_FALSE(rec.saturated);
}

TEST(PlantEmulator, AppliesDelayedCommandAtItsArrivalInstant) {
  PlantEmulator plant(Config(model::FaultSchedule::Healthy()));
  ASSERT_TRUE(plant.ScheduleCommand(2.0, 0.0));
  (void)plant.AdvancePeriod();  // period 0 with u = 2
  const PlantState s1 = plant.state();
  // Period 1: the new command arrives 0.3 ms late.
  ASSERT_TRUE(plant.ScheduleCommand(-4.0, plant.time_s() + 0.3e-3));
  EXPECT_EQ(plant.command_Nm(), 2.0);
  const PeriodRecord rec = plant.AdvancePeriod();
  const PlantParams p = hil::testing::Example1Plant();
  const PlantState mid = IntegrateSegment(p, s1, 2.0, (1e-3 + 0.3e-3) - 1e-3, 2.5e-4);
  const PlantState by_hand = IntegrateSegment(p, mid, -4.0, 2e-3 - 1.3e-3, 2.5e-4);
  EXPECT_NEAR(plant.state().position_rad, by_hand.position_rad, 1e-15);
  EXPECT_NEAR(plant.state().velocity_rad_s, by_hand.velocity_rad_s, 1e-12);
  EXPECT_EQ(rec.u_Nm, -4.0);
  EXPECT_EQ(plant.command_Nm(), -4.0);
}

TEST(PlantEmulator, CommandLateByOnePeriodTakesEffectAtNextPeriodStart) {
  PlantEmulator a(Config(model::FaultSchedule::Healthy()));
  PlantEmulator b(Config(model::FaultSchedule::Healthy()));
  ASSERT_TRUE(a.ScheduleCommand(3.0, 1e-3));  // sent at t_0, arrives at t_1
  const PeriodRecord r0 = a.AdvancePeriod();
  EXPECT_EQ(r0.u_Nm, 0.0);  // period 0 still ran on the initial u = 0
  (void)a.AdvancePeriod();
  (void)b.AdvancePeriod();  // b: u = 0 over period 0, then 3 over period 1
  ASSERT_TRUE(b.ScheduleCommand(3.0, b.time_s()));
  (void)b.AdvancePeriod();
  EXPECT_EQ(a.state().position_rad, b.state().position_rad);
  EXPECT_EQ(a.state().velocity_rad_s, b.state().velocity_rad_s);
}

TEST(PlantEmulator, HoldsCommandOverPeriodsUntilNextOne) {
  PlantEmulator plant(Config(model::FaultSchedule::Healthy()));
  ASSERT_TRUE(plant.ScheduleCommand(1.5, 0.0));
  for (int k = 0; k < 7; ++k) {
    const PeriodRecord r = plant.AdvancePeriod();
    EXPECT_EQ(r.u_Nm, 1.5);
    EXPECT_EQ(r.tau_Nm, 1.5);
  }
  const PlantState s = HeldFromRest(1.5, 7);
  EXPECT_EQ(plant.state().position_rad, s.position_rad);
  EXPECT_EQ(plant.state().velocity_rad_s, s.velocity_rad_s);
  EXPECT_EQ(plant.step(), 7U);
  EXPECT_DOUBLE_EQ(plant.time_s(), 7e-3);
}

TEST(PlantEmulator, RefusesCommandsWhenQueueIsFullAndKeepsThemOrdered) {
  PlantEmulator plant(Config(model::FaultSchedule::Healthy()));
  // Scheduled in reverse time order: the queue sorts them.
  for (std::size_t i = 0; i < PlantEmulator::kMaxPending; ++i) {
    const double at = 1e-3 * static_cast<double>(PlantEmulator::kMaxPending - i);
    ASSERT_TRUE(plant.ScheduleCommand(static_cast<double>(PlantEmulator::kMaxPending - i), at))
        << i;
  }
  EXPECT_FALSE(plant.ScheduleCommand(99.0, 0.0));
  // Command j (u = j) arrives at t_j: period j runs on u = j.
  for (int k = 0; k < 5; ++k) {
    const PeriodRecord r = plant.AdvancePeriod();
    EXPECT_EQ(r.u_Nm, static_cast<double>(k)) << k;  // k = 0: initial u = 0
  }
  // Room again once commands have been applied.
  EXPECT_TRUE(plant.ScheduleCommand(7.0, 1.0));
}

TEST(PlantEmulator, OverrideReplacesScheduleUntilCleared) {
  PlantEmulator plant(Config(SwitchAt(0.0025, 0.7)));
  ASSERT_TRUE(plant.ScheduleCommand(4.0, 0.0));
  plant.SetDeltaOverride(0.5);
  EXPECT_TRUE(plant.delta_override_active());
  EXPECT_EQ(plant.DeltaAt(0.0), 0.5);
  EXPECT_EQ(plant.DeltaAt(1.0), 0.5);
  for (int k = 0; k < 4; ++k) {  // across the scheduled switch at 2.5 ms
    const PeriodRecord r = plant.AdvancePeriod();
    EXPECT_EQ(r.delta, 0.5);
    EXPECT_DOUBLE_EQ(r.tau_Nm, 2.0);
  }
  EXPECT_EQ(plant.state().velocity_rad_s, HeldFromRest(2.0, 4).velocity_rad_s);

  plant.ClearDeltaOverride();
  EXPECT_FALSE(plant.delta_override_active());
  EXPECT_EQ(plant.DeltaAt(0.0), 1.0);
  EXPECT_EQ(plant.DeltaAt(0.004), 0.7);
  const PeriodRecord r = plant.AdvancePeriod();
  EXPECT_EQ(r.delta, 0.7);
  EXPECT_DOUBLE_EQ(r.tau_Nm, 2.8);
}

TEST(PlantEmulator, ReportsSaturationWhenLossTimesCommandReachesLimit) {
  PlantEmulator plant(Config(model::FaultSchedule::Healthy()));
  ASSERT_TRUE(plant.ScheduleCommand(20.0, 0.0));
  const PeriodRecord r = plant.AdvancePeriod();
  EXPECT_TRUE(r.saturated);
  EXPECT_EQ(r.tau_Nm, 9.5);
}

}  // namespace
}  // namespace hil::plant
