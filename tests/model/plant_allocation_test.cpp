// The plant emulator and its lockstep stepper allocate nothing per period
// (their queue has a fixed capacity): 10^5 periods through LockstepPlant —
// State frame, Command validation, a Δ switch inside the window, the
// command applied half a period late — counted by the process-wide
// allocation counter (common/host/alloc_counter), which first proves it sees
// an allocation. Also with every sensor fault on, and every reference shape.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "common/host/alloc_counter.hpp"
#include "common/model/reference.hpp"
#include "common/protocol/messages.hpp"
#include "hil_plant/emulator/lockstep_plant.hpp"
#include "hil_plant/emulator/run_metrics.hpp"
#include "tests/support/paper_configs.hpp"

namespace {

TEST(PlantAllocation, CounterSeesAnAllocation) {
  const uint64_t before = hil::host::AllocationCount();
  auto p = std::make_unique<int>(3);
  EXPECT_GT(hil::host::AllocationCount(), before);
  EXPECT_EQ(*p, 3);
}

TEST(PlantAllocation, LockstepPeriodsMakeNoHeapAllocation) {
  hil::plant::PlantEmulatorConfig pc;
  pc.params = hil::testing::Example2Plant();
  pc.period_s = 1e-3;
  hil::model::FaultSchedule sched;
  (void)sched.Add(0.0, 1.0);
  (void)sched.Add(10.0, 0.5);
  (void)sched.Add(30.0, 1.0);
  sched.set_delta_min(0.5);
  pc.schedule = sched;
  hil::plant::LockstepPlant plant(pc, 0, 0.5e-3);
  hil::plant::RunMetrics metrics;
  const uint64_t before = hil::host::AllocationCount();
  uint8_t counter = 0;
  for (int k = 0; k < 100000; ++k) {
    const hil::protocol::CanFrame state = plant.StateFrame();
    hil::protocol::StateMsg s{};
    ASSERT_EQ(hil::protocol::Decode(state, s), hil::protocol::DecodeStatus::kOk);
    counter = hil::protocol::NextCounter(counter);
    hil::protocol::CanFrame cmd{};
    (void)hil::protocol::Encode(hil::protocol::CommandMsg{-0.5 * s.position_rad, counter,
                                                           s.counter, 0, state.data[0]},
                                0, cmd);
    ASSERT_TRUE(plant.Offer(cmd));
    const hil::plant::PeriodRecord rec = plant.Advance();
    hil::plant::AddPeriod(metrics, rec, 0.0, plant.command_Nm());
  }
  EXPECT_EQ(hil::host::AllocationCount() - before, 0u);
  EXPECT_EQ(metrics.Summary().periods, 100000u);
}

// The same with every [fault.sensor] kind on (stuck, spike, NaN, bias and
// drift, seeded noise, dropouts): the stage and its per-kind counts are
// arithmetic on fixed members.
TEST(PlantAllocation, SensorFaultStageMakesNoHeapAllocation) {
  hil::plant::PlantEmulatorConfig pc;
  pc.params = hil::testing::Example2Plant();
  pc.period_s = 1e-3;
  hil::model::SensorFaultConfig& f = pc.sensor;
  f.stuck_from_s = 10.0;
  f.stuck_s = 0.5;
  f.spike_at_s = 20.0;
  f.spike_rad = 0.1;
  f.nan_from_s = 30.0;
  f.nan_s = 0.05;
  f.bias_rad = 0.01;
  f.drift_rad_s = 0.001;
  f.noise_rad = 0.001;
  f.dropout_share = 0.01;
  f.dropout_periods = 3;
  hil::plant::LockstepPlant plant(pc, 0, 0.0);
  hil::plant::RunMetrics metrics;
  const uint64_t before = hil::host::AllocationCount();
  for (int k = 0; k < 100000; ++k) {
    (void)plant.StateFrames();                             // State k, through the sensor stage
    const hil::plant::PeriodRecord rec = plant.Advance();  // no Command: the drive holds
    hil::plant::AddPeriod(metrics, rec, 0.0, plant.command_Nm());
  }
  EXPECT_EQ(hil::host::AllocationCount() - before, 0u);
  const hil::plant::SensorFaultPeriods c = metrics.Summary().sensor_fault_periods;
  EXPECT_EQ(c.stuck, 500u);
  EXPECT_EQ(c.noise, 100000u);
  EXPECT_GT(c.dropout, 0u);
}

// Every reference shape evaluates without the heap (the table reads the
// rows it points to).
TEST(PlantAllocation, ReferenceShapesMakeNoHeapAllocation) {
  static const double t[] = {0.0, 1.0, 2.0, 3.0}, x[] = {0.0, 0.5, 0.5, 0.0},
                      v[] = {0.0, 0.25, -0.25, 0.0};
  double sum = 0.0;
  const uint64_t before = hil::host::AllocationCount();
  for (const auto& n : hil::fields::EnumTable<hil::model::ReferenceShape>::kNames) {
    hil::model::ReferenceTrajectory<double> r;
    r.shape = n.value;
    r.amplitude_rad = 0.5;
    r.angular_frequency_rad_s = 1.0;
    r.goal_rad = 1.0;
    r.step_rad = 0.5;
    r.rate_rad_s = 0.1;
    r.f0_hz = 0.1;
    r.f1_hz = 1.0;
    r.table = {t, x, v, 4};
    for (int k = 0; k < 10000; ++k) sum += r.At(k * 1e-3).position_rad;
  }
  EXPECT_EQ(hil::host::AllocationCount() - before, 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
