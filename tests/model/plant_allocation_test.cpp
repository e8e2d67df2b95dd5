// The plant emulator and its lockstep stepper allocate nothing per period
// (their queue has a fixed capacity): 10^5 periods through LockstepPlant —
// State frame, Command validation, a Δ switch inside the window, the
// command applied half a period late — counted by the process-wide
// allocation counter (common/host/alloc_counter), which first proves it sees
// an allocation.
#include <gtest/gtest.h>

#include <memory>

#include "common/host/alloc_counter.hpp"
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

}  // namespace
