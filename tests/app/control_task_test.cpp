// The firmware's control task over the in-memory bus: lockstep and real-time
// behaviour, validation of every frame, the safe state, no heap in the loop,
// and the one-loop property: the task + plant over the bus codec give the
// same bits as hil-sim's engine.
#include "firmware/app/control_task.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "common/config/scenario.hpp"
#include "common/bus/memory_bus.hpp"
#include "common/host/alloc_counter.hpp"
#include "hil_plant/sim/closed_loop.hpp"

namespace {

using hil::app::ControlTask;
using hil::app::ControlTaskConfig;
using hil::protocol::CanFrame;
namespace protocol = hil::protocol;

hil::config::Scenario Example2() {
  auto l = hil::config::LoadScenario(HIL_SOURCE_DIR "/scenarios/paper/example2_spsd.toml");
  EXPECT_TRUE(l) << l.error.Message();
  return *l.value;
}

ControlTaskConfig TaskConfig(const hil::config::Scenario& s) {
  ControlTaskConfig c;
  c.law = hil::config::LawConfigFor(s.controller, s.controller.run.period_s());
  c.node_id = 0;
  c.status_every = 0;
  return c;
}

class Harness {
 public:
  explicit Harness(const hil::config::Scenario& s) : task(TaskConfig(s), bus.a()) {}

  void SendFromPlant(const CanFrame& f) { ASSERT_TRUE(bus.b().Send(f)); }
  void SendState(double x, double v, uint8_t counter) {
    CanFrame f{};
    ASSERT_EQ(protocol::Encode(protocol::StateMsg{x, v, counter}, 0, f),
              protocol::EncodeStatus::kOk);
    SendFromPlant(f);
  }
  void Start(protocol::RunCommand cmd) {
    CanFrame f{};
    (void)protocol::Encode(protocol::RunControlMsg{cmd, 1000000, rc_counter++}, 0, f);
    SendFromPlant(f);
    task.Poll();
  }
  // Next Command frame the task sent (skipping status frames).
  bool NextCommand(protocol::CommandMsg& c) {
    CanFrame f{};
    while (bus.b().Receive(f)) {
      if (protocol::MessageIdOf(f.id) == static_cast<uint8_t>(protocol::MessageId::kCommand)) {
        return protocol::Decode(f, c) == protocol::DecodeStatus::kOk;
      }
    }
    return false;
  }

  hil::bus::MemoryBus<> bus;
  ControlTask<double> task;
  uint8_t rc_counter = 0;
};

TEST(ControlTaskLockstep, AnswersEachNewStateWithOneCommandEchoingItsCounter) {
  Harness h(Example2());
  h.Start(protocol::RunCommand::kStartLockstep);
  ASSERT_TRUE(h.task.started());
  for (uint8_t k = 0; k < 20; ++k) {
    h.SendState(0.01 * k, 0.1, k & 0x0F);
    h.task.Poll();
    ASSERT_TRUE(h.task.ServiceLockstep());
    protocol::CommandMsg c{};
    ASSERT_TRUE(h.NextCommand(c));
    EXPECT_EQ(c.echo_counter, k & 0x0F);
    EXPECT_EQ(c.flags & protocol::kFwFlagSafeState, 0);
  }
  EXPECT_EQ(h.task.counters().steps, 20u);
  EXPECT_EQ(h.task.step(), 19u);
}

TEST(ControlTaskLockstep, RepeatedStateGetsTheSameCommandWithoutSteppingAgain) {
  Harness h(Example2());
  h.Start(protocol::RunCommand::kStartLockstep);
  h.SendState(0.0, 0.0, 0);
  h.task.Poll();
  ASSERT_TRUE(h.task.ServiceLockstep());
  protocol::CommandMsg first{}, again{};
  ASSERT_TRUE(h.NextCommand(first));
  h.SendState(0.0, 0.0, 0);  // the plant re-sends: our Command was lost
  h.task.Poll();
  ASSERT_TRUE(h.task.ServiceLockstep());
  ASSERT_TRUE(h.NextCommand(again));
  EXPECT_EQ(h.task.counters().steps, 1u);
  EXPECT_EQ(h.task.counters().states_repeated, 1u);
  EXPECT_EQ(again.counter, first.counter);
  EXPECT_EQ(again.u_Nm, first.u_Nm);
}

// The plant's sensor has no valid reading (NaN, sent as NotAvailable): the
// task does not step the law on it, counts it, answers u = 0 from its safe
// state with InputRejected, and steps again on the next valid reading.
TEST(ControlTaskLockstep, NotAvailableReadingIsCountedAnsweredSafeAndNeverSteppedOn) {
  Harness h(Example2());
  h.Start(protocol::RunCommand::kStartLockstep);
  h.SendState(0.1, 0.0, 0);
  h.task.Poll();
  ASSERT_TRUE(h.task.ServiceLockstep());
  protocol::CommandMsg c{};
  ASSERT_TRUE(h.NextCommand(c));
  ASSERT_NE(c.u_Nm, 0.0);
  CanFrame f{};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(protocol::Encode(protocol::StateMsg{nan, nan, 1}, 0, f),
            protocol::EncodeStatus::kNotFinite);
  h.SendFromPlant(f);
  h.task.Poll();
  ASSERT_TRUE(h.task.ServiceLockstep());
  ASSERT_TRUE(h.NextCommand(c));
  EXPECT_EQ(c.echo_counter, 1);
  EXPECT_EQ(c.u_Nm, 0.0);
  EXPECT_NE(c.flags & protocol::kFwFlagSafeState, 0);
  EXPECT_NE(c.flags & protocol::kFwFlagInputRejected, 0);
  EXPECT_EQ(h.task.counters().readings_unavailable, 1u);
  EXPECT_EQ(h.task.counters().rejected_by_controller, 1u);
  // A valid reading again: stepped on, out of the safe state.
  h.SendState(0.1, 0.0, 2);
  h.task.Poll();
  ASSERT_TRUE(h.task.ServiceLockstep());
  ASSERT_TRUE(h.NextCommand(c));
  EXPECT_EQ(c.flags & protocol::kFwFlagSafeState, 0);
  EXPECT_NE(c.u_Nm, 0.0);
  EXPECT_EQ(h.task.counters().readings_unavailable, 1u);
  EXPECT_EQ(h.task.counters().steps, 3u);
}

// A State on the State id before the start (a flood frame that happened to
// have a valid CRC) is not the run's: after the start, State 0 is stepped on
// as step 0, exactly as without it (it shifted the step index by its counter
// gap: the flood test's silent divergence at period 0).
TEST(ControlTaskLockstep, StatesBeforeTheStartAreForgottenAtTheStart) {
  const hil::config::Scenario s = Example2();
  Harness clean(s), flooded(s);
  flooded.SendState(3.0, -2.0, 14);  // counter 14: State 0 would be 2 ahead
  flooded.task.Poll();
  for (Harness* h : {&clean, &flooded}) {
    h->Start(protocol::RunCommand::kStartLockstep);
    EXPECT_FALSE(h->task.ServiceLockstep());  // nothing new since the start
    for (uint8_t k = 0; k < 3; ++k) {
      h->SendState(1.0 + 0.01 * k, 0.0, k);
      h->task.Poll();
      ASSERT_TRUE(h->task.ServiceLockstep());
      ASSERT_EQ(h->task.step(), k);
    }
  }
  for (uint8_t k = 0; k < 3; ++k) {
    protocol::CommandMsg a{}, b{};
    ASSERT_TRUE(clean.NextCommand(a));
    ASSERT_TRUE(flooded.NextCommand(b));
    EXPECT_EQ(a.u_Nm, b.u_Nm) << "period " << int{k};
    EXPECT_EQ(a.echo_counter, b.echo_counter);
  }
  EXPECT_EQ(flooded.task.counters().steps, 3u);
}

TEST(ControlTaskLockstep, CorruptShortAndForeignFramesAreCountedAndNeverUsed) {
  Harness h(Example2());
  h.Start(protocol::RunCommand::kStartLockstep);
  CanFrame good{};
  (void)protocol::Encode(protocol::StateMsg{0.5, 0.0, 0}, 0, good);
  CanFrame bad_crc = good;
  bad_crc.data[3] ^= 0x40;
  CanFrame short_frame = good;
  short_frame.dlc = 7;
  CanFrame other_node = good;
  other_node.id = protocol::MakeCanId(protocol::MessageId::kState, 3);
  h.SendFromPlant(bad_crc);
  h.SendFromPlant(short_frame);
  h.SendFromPlant(other_node);
  h.task.Poll();
  EXPECT_FALSE(h.task.ServiceLockstep());
  EXPECT_EQ(h.task.counters().steps, 0u);
  EXPECT_EQ(h.task.counters().state_e2e.Of(protocol::E2eResult::kBadCrc), 1u);
  EXPECT_EQ(h.task.counters().state_e2e.Of(protocol::E2eResult::kBadLength), 1u);
  EXPECT_EQ(h.task.counters().frames_ignored, 1u);
  EXPECT_EQ(h.task.rejected_frames(), 2u);
  h.SendFromPlant(good);
  h.task.Poll();
  EXPECT_TRUE(h.task.ServiceLockstep());
}

TEST(ControlTaskRealTime, NoFreshStateHoldsFlagsStaleThenEntersSafeState) {
  Harness h(Example2());
  h.Start(protocol::RunCommand::kStartRealTime);
  h.SendState(0.0, 0.0, 0);
  h.task.Poll();
  h.task.TickRealTime(false);
  protocol::CommandMsg c{};
  ASSERT_TRUE(h.NextCommand(c));
  const double u0 = c.u_Nm;
  EXPECT_NE(u0, 0.0);
  for (int i = 0; i < 4; ++i) {  // stale_limit = 5
    h.task.TickRealTime(false);
    ASSERT_TRUE(h.NextCommand(c));
    EXPECT_NE(c.flags & protocol::kFwFlagStateStale, 0);
    EXPECT_EQ(c.flags & protocol::kFwFlagSafeState, 0);
    EXPECT_EQ(c.u_Nm, u0);  // held
  }
  h.task.TickRealTime(false);
  ASSERT_TRUE(h.NextCommand(c));
  EXPECT_NE(c.flags & protocol::kFwFlagSafeState, 0);
  EXPECT_EQ(c.u_Nm, 0.0);
}

// Blind, not faulty: a safe state entered because no State came (a stalled
// plant process, a link outage) ends with the first fresh State, which is
// stepped on at once; the latch of a forced safe state (below) is not cut.
TEST(ControlTaskRealTime, SafeStateFromStalenessEndsWithTheFirstFreshState) {
  Harness h(Example2());
  h.Start(protocol::RunCommand::kStartRealTime);
  h.SendState(0.1, 0.0, 0);
  h.task.Poll();
  h.task.TickRealTime(false);
  protocol::CommandMsg c{};
  ASSERT_TRUE(h.NextCommand(c));
  for (int i = 0; i < 8; ++i) {  // stale_limit = 5: safe from the 5th
    h.task.TickRealTime(false);
    ASSERT_TRUE(h.NextCommand(c));
  }
  ASSERT_NE(c.flags & protocol::kFwFlagSafeState, 0);
  EXPECT_EQ(c.u_Nm, 0.0);
  const uint64_t steps_before = h.task.counters().steps;
  h.SendState(0.1, 0.0, 1);
  h.task.Poll();
  h.task.TickRealTime(false);
  ASSERT_TRUE(h.NextCommand(c));
  EXPECT_EQ(c.flags & protocol::kFwFlagSafeState, 0);
  EXPECT_NE(c.u_Nm, 0.0);
  EXPECT_EQ(h.task.counters().steps, steps_before + 1) << "stepped on the fresh State";
  EXPECT_EQ(h.task.counters().safe_entries, 1u);
  EXPECT_EQ(h.task.counters().safe_exits, 1u);
  // Forced while blind-safe: the forced latch (safe_recovery) holds.
  for (int i = 0; i < 5; ++i) h.task.TickRealTime(false);
  h.task.EnterSafeState();
  h.SendState(0.1, 0.0, 2);
  h.task.Poll();
  h.task.TickRealTime(false);
  ASSERT_TRUE(h.NextCommand(c));
  while (h.NextCommand(c)) {
  }
  EXPECT_NE(c.flags & protocol::kFwFlagSafeState, 0) << "one fresh State does not end a forced one";
}

TEST(ControlTaskRealTime, SafeStateIsLatchedUntilEnoughHealthyPeriodsAndFreezesTheController) {
  Harness h(Example2());
  h.Start(protocol::RunCommand::kStartRealTime);
  uint8_t counter = 0;
  auto period = [&](bool overran) {
    h.SendState(0.1, 0.0, counter++ & 0x0F);
    h.task.Poll();
    h.task.TickRealTime(overran);
    protocol::CommandMsg c{};
    EXPECT_TRUE(h.NextCommand(c));
    return c;
  };
  period(false);
  const uint64_t steps_before = h.task.counters().steps;
  h.task.EnterSafeState();  // e.g. k consecutive overruns
  for (int i = 0; i < 9; ++i) {
    const protocol::CommandMsg c = period(false);
    EXPECT_EQ(c.u_Nm, 0.0);
    EXPECT_NE(c.flags & protocol::kFwFlagSafeState, 0);
  }
  EXPECT_EQ(h.task.counters().steps, steps_before) << "controller must not step while safe";
  period(true);  // an overrun restarts the recovery count
  for (int i = 0; i < 9; ++i) EXPECT_EQ(period(false).u_Nm, 0.0);
  const protocol::CommandMsg resumed = period(false);  // 10th healthy period
  EXPECT_EQ(resumed.flags & protocol::kFwFlagSafeState, 0);
  EXPECT_NE(resumed.u_Nm, 0.0);
  EXPECT_EQ(h.task.counters().safe_entries, 1u);
  EXPECT_EQ(h.task.counters().safe_exits, 1u);
}

// The task and the plant emulator exchanging real frames over the in-memory
// bus reproduce hil-sim's engine (protocol::Quantize) bit for bit, and the
// loop allocates nothing.
TEST(ControlTaskClosedLoop, OverTheBusCodecMatchesHilSimBitForBitWithoutHeap) {
  const hil::config::Scenario s = Example2();
  const double period = s.controller.run.period_s();
  hil::plant::SimOptions opt = hil::plant::OptionsFrom(s.controller.run);
  opt.duration_s = 12.0;
  hil::plant::RunMetrics sim_metrics;
  hil::plant::RunLog sim_log;
  ASSERT_TRUE(hil::plant::RunClosedLoop<double>(s, opt, sim_metrics, &sim_log));

  Harness h(s);
  h.Start(protocol::RunCommand::kStartLockstep);
  hil::plant::PlantEmulator plant(hil::plant::PlantConfigFor(s, period));
  hil::plant::RunMetrics metrics;
  const uint64_t n = hil::plant::PeriodCount(opt);
  std::vector<double> u_log;
  u_log.reserve(n);
  const uint64_t allocs_before = hil::host::AllocationCount();
  for (uint64_t k = 0; k < n; ++k) {
    CanFrame f{};
    (void)protocol::Encode(protocol::StateMsg{plant.state().position_rad,
                                              plant.state().velocity_rad_s,
                                              static_cast<uint8_t>(k & 0x0F)},
                           0, f);
    (void)h.bus.b().Send(f);
    h.task.Poll();
    (void)h.task.ServiceLockstep();
    protocol::CommandMsg c{};
    ASSERT_TRUE(h.NextCommand(c));
    (void)plant.ScheduleCommand(c.u_Nm, plant.time_s());
    const hil::plant::PeriodRecord rec = plant.AdvancePeriod();
    const auto ref = s.controller.reference.At(rec.t_s);
    metrics.Add(rec.t_s, rec.start.position_rad - ref.position_rad, rec.u_Nm, rec.tau_Nm,
                rec.delta, rec.saturated);
    u_log.push_back(c.u_Nm);
  }
  const uint64_t allocs = hil::host::AllocationCount() - allocs_before;
  EXPECT_EQ(allocs, 0u) << "over " << n << " periods";
  const auto a = metrics.Summary();
  const auto b = sim_metrics.Summary();
  EXPECT_EQ(a.rms_error_rad, b.rms_error_rad);
  EXPECT_EQ(a.rms_error_after_5s_rad, b.rms_error_after_5s_rad);
  EXPECT_EQ(a.peak_abs_u_Nm, b.peak_abs_u_Nm);
  EXPECT_EQ(a.final_abs_error_rad, b.final_abs_error_rad);
  for (std::size_t i = 0; i < sim_log.rows().size(); ++i) {
    ASSERT_EQ(u_log[i], sim_log.rows()[i].u_Nm) << "period " << i;
  }
}

}  // namespace
