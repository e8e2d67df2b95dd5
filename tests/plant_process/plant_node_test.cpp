// hil-plant's node (hil_plant/process/plant_node) without vcan0: over the
// in-memory bus against the firmware's ControlTask, driven as the process
// shell drives it. Lockstep gives hil-sim's bits; lost frames cost a
// re-send, not the run; silence and a wrong protocol version end the run
// with their status; a Command that answers no State the plant sent is never
// applied.
#include "hil_plant/process/plant_node.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "common/bus/memory_bus.hpp"
#include "common/config/law_config.hpp"
#include "firmware/app/control_task.hpp"
#include "hil_plant/sim/closed_loop.hpp"

namespace {

using hil::plant::PlantNode;
using hil::plant::PlantNodeOptions;
using hil::plant::PlantNodeStats;
using hil::plant::PlantRunStatus;
namespace protocol = hil::protocol;

constexpr int64_t kSliceNs = 100'000'000;  // the shell's wait slice [ns]

hil::config::Scenario Example2() {
  auto l = hil::config::LoadScenario(HIL_SOURCE_DIR "/scenarios/paper/example2_spsd.toml");
  EXPECT_TRUE(l) << l.error.Message();
  return *l.value;
}

PlantNodeOptions Options(const hil::config::Scenario& s, double duration_s) {
  PlantNodeOptions o;
  o.lockstep = true;
  o.sim = hil::plant::OptionsFrom(s.controller.run);
  o.sim.duration_s = duration_s;
  o.node_id = s.controller.run.node_id;
  o.quiet = true;
  o.start_timeout_s = 1.0;
  o.peer_timeout_s = 0.5;
  return o;
}

// The plant node and the firmware task in one thread, over MemoryBus, with a
// fake clock advancing one wait slice per empty wait.
struct Bench {
  explicit Bench(const hil::config::Scenario& s, const PlantNodeOptions& o)
      : scenario(s),
        options(o),
        recorder(s.controller.reference, hil::plant::LogStride(o.sim), metrics, &log),
        task(TaskConfig(s), bus.a()),
        node(s, options, bus.b(), recorder) {
    log.Reserve(static_cast<std::size_t>(hil::plant::PeriodCount(o.sim)) + 1);
  }

  static hil::app::ControlTaskConfig TaskConfig(const hil::config::Scenario& s) {
    hil::app::ControlTaskConfig c;
    c.law = hil::config::LawConfigFor(s.controller, s.controller.run.period_s());
    c.node_id = static_cast<uint8_t>(s.controller.run.node_id);
    c.status_every = 0;
    return c;
  }

  // One turn of the firmware (if alive) and one of the plant's shell.
  void Turn() {
    if (firmware_alive) {
      if (!task.started()) task.AnnounceWaiting();
      task.Poll();
      (void)task.ServiceLockstep();
      if (drop_next_command) DropCommands();
    }
    const bool got = bus.b().WaitReadable(0);
    node.Poll();
    if (!got) now_ns += kSliceNs;
    if (node.started()) {
      node.ServiceLockstep(!got);
    } else {
      node.ServiceStart(!got, now_ns);
    }
  }

  void RunToEnd(int max_turns = 10'000'000) {
    for (int i = 0; i < max_turns && !node.done(); ++i) Turn();
  }

  // Takes the Commands the task just sent off the bus (a lost frame).
  void DropCommands() {
    protocol::CanFrame kept[8];
    int n = 0;
    protocol::CanFrame f{};
    while (bus.b().Receive(f)) {
      if (protocol::MessageIdOf(f.id) == static_cast<uint8_t>(protocol::MessageId::kCommand)) {
        drop_next_command = false;
        ++dropped;
      } else if (n < 8) {
        kept[n++] = f;
      }
    }
    for (int i = 0; i < n; ++i) ASSERT_TRUE(bus.a().Send(kept[i]));  // reinject (to b)
  }

  const hil::config::Scenario& scenario;
  PlantNodeOptions options;
  hil::plant::RunMetrics metrics;
  hil::plant::RunLog log;
  hil::plant::RunRecorder recorder;
  hil::bus::MemoryBus<64> bus;
  hil::app::ControlTask<double> task;
  PlantNode node;
  int64_t now_ns = 1;
  bool firmware_alive = true;
  bool drop_next_command = false;
  int dropped = 0;
};

void ExpectSameRows(const hil::plant::RunLog& a, const hil::plant::RunLog& b) {
  ASSERT_EQ(a.rows().size(), b.rows().size());
  for (std::size_t i = 0; i < a.rows().size(); ++i) {
    const hil::plant::LogRow& x = a.rows()[i];
    const hil::plant::LogRow& y = b.rows()[i];
    // The plant's side: every value of the row, bit for bit (θ̂ is the
    // firmware's, not the plant's: NaN here, filled by hil-sim).
    ASSERT_EQ(std::memcmp(&x, &y, offsetof(hil::plant::LogRow, theta_hat)), 0) << "row " << i;
  }
}

TEST(PlantNodeTest, LockstepOverMemoryBusGivesHilSimBits) {
  const hil::config::Scenario s = Example2();
  Bench bench(s, Options(s, 3.0));
  bench.RunToEnd();
  ASSERT_EQ(bench.node.status(), PlantRunStatus::kOk);
  EXPECT_EQ(bench.node.stats().periods, 3000u);
  EXPECT_EQ(bench.node.stats().states_resent, 0u);
  bench.task.Poll();
  EXPECT_TRUE(bench.task.stop_requested()) << "the firmware got the RunControl stop";

  hil::plant::RunMetrics sim_metrics;
  hil::plant::RunLog sim_log;
  ASSERT_TRUE(hil::plant::RunClosedLoop<double>(s, bench.options.sim, sim_metrics, &sim_log));
  ExpectSameRows(bench.log, sim_log);
  EXPECT_EQ(bench.metrics.Summary().rms_error_rad, sim_metrics.Summary().rms_error_rad);
}

TEST(PlantNodeTest, LostCommandCostsOneResendAndNotTheRun) {
  const hil::config::Scenario s = Example2();
  Bench bench(s, Options(s, 1.0));
  for (int i = 0; i < 200000 && bench.node.stats().periods < 100; ++i) bench.Turn();
  bench.drop_next_command = true;
  bench.RunToEnd();
  ASSERT_EQ(bench.node.status(), PlantRunStatus::kOk);
  EXPECT_EQ(bench.dropped, 1);
  EXPECT_EQ(bench.node.stats().states_resent, 1u);
  EXPECT_EQ(bench.task.counters().states_repeated, 1u) << "the repeat was answered, not stepped";

  hil::plant::RunMetrics sim_metrics;
  hil::plant::RunLog sim_log;
  ASSERT_TRUE(hil::plant::RunClosedLoop<double>(s, bench.options.sim, sim_metrics, &sim_log));
  ExpectSameRows(bench.log, sim_log);
}

TEST(PlantNodeTest, NoFirmwareEndsWithStartTimeout) {
  const hil::config::Scenario s = Example2();
  Bench bench(s, Options(s, 1.0));
  bench.firmware_alive = false;
  bench.RunToEnd(1000);
  EXPECT_EQ(bench.node.status(), PlantRunStatus::kStartTimeout);
  EXPECT_EQ(bench.node.stats().periods, 0u);
}

TEST(PlantNodeTest, SilentFirmwareEndsWithPeerTimeout) {
  const hil::config::Scenario s = Example2();
  Bench bench(s, Options(s, 1.0));
  for (int i = 0; i < 200000 && bench.node.stats().periods < 50; ++i) bench.Turn();
  bench.firmware_alive = false;
  bench.RunToEnd(1000);
  EXPECT_EQ(bench.node.status(), PlantRunStatus::kPeerTimeout);
  // 50 answered periods, then the drive's own: timeout_periods + 10 more
  // without Commands, under supervision, before the run ends.
  const uint32_t n = s.plant.supervision.timeout_periods;
  const PlantNodeStats st = bench.node.stats();
  EXPECT_EQ(st.periods, 50u + n + 10u);
  // Re-sent every slice until the peer timeout (0.5 s / 0.1 s + 1 waits).
  EXPECT_EQ(st.states_resent, 6u);
  // Safe state within N periods of the last good Command, from the log.
  EXPECT_EQ(st.last_command_step, 49);
  EXPECT_EQ(st.first_safe_step, 49 + static_cast<int64_t>(n));
  const auto& rows = bench.log.rows();
  ASSERT_EQ(rows.size(), 50u + n + 10u);
  for (std::size_t k = 50; k < rows.size(); ++k) {
    const bool safe = k >= 50 + n - 1;
    EXPECT_EQ(rows[k].plant_safe, safe) << "period " << k;
    if (safe) {
      EXPECT_EQ(rows[k].tau_Nm, 0.0) << "STO: tau = 0 in period " << k;
    }
  }
}

// Real time: the firmware's hello, the plant's start.
bool StartRealTime(Bench& bench) {
  for (int i = 0; i < 100 && !bench.node.started(); ++i) {
    bench.task.AnnounceWaiting();
    bench.node.Poll();
    bench.node.ServiceStart(false, bench.now_ns);
    bench.task.Poll();
  }
  return bench.node.started();
}

// Real time, the drive's timeout: a late wake of the plant process (a VM
// stall of 10 periods) integrates the missed periods with the held command
// and does not trip the timeout (no State went out in them: no controller
// could have answered); a firmware that stops answering trips it after
// timeout_periods of the plant's own States.
TEST(PlantNodeTest, RealTimeLateWakeDoesNotTripTheTimeoutASilentFirmwareDoes) {
  const hil::config::Scenario s = Example2();
  PlantNodeOptions o = Options(s, 1.0);
  o.lockstep = false;
  Bench bench(s, o);
  const int64_t period_ns = 1'000'000;  // Example 2: 1 kHz
  ASSERT_TRUE(StartRealTime(bench));
  auto firmware_answers = [&] {
    bench.task.Poll();
    bench.task.TickRealTime(false);
  };
  for (int k = 0; k < 20; ++k) {  // on time, answered
    firmware_answers();
    bench.node.Poll();
    bench.node.TickRealTime(bench.node.next_tick_ns());
  }
  ASSERT_EQ(bench.node.stats().safe_entries, 0u);
  const uint64_t before = bench.node.stats().periods;
  firmware_answers();
  bench.node.Poll();
  bench.node.TickRealTime(bench.node.next_tick_ns() + 9 * period_ns);  // 10 periods late
  EXPECT_EQ(bench.node.stats().periods, before + 10) << "the late wake integrates what it missed";
  EXPECT_EQ(bench.node.stats().safe_entries, 0u) << "the plant's own stall is not the drive's timeout";
  for (int k = 0; k < 5; ++k) {  // answered again, on time
    firmware_answers();
    bench.node.Poll();
    bench.node.TickRealTime(bench.node.next_tick_ns());
  }
  EXPECT_EQ(bench.node.stats().safe_entries, 0u);
  const uint32_t n = s.plant.supervision.timeout_periods;
  for (uint32_t k = 0; k < n; ++k) {  // the firmware is silent
    bench.node.Poll();
    bench.node.TickRealTime(bench.node.next_tick_ns());
  }
  EXPECT_EQ(bench.node.stats().safe_entries, 1u) << "N unanswered States: the safe reaction";
  ASSERT_FALSE(bench.log.rows().empty());
  EXPECT_TRUE(bench.log.rows().back().plant_safe);
  EXPECT_EQ(bench.log.rows().back().tau_Nm, 0.0);
}

// ... and a firmware that died just before the plant's late wake is timed out
// within N periods of its last Command, as on a clock: the unanswered State
// before the stall starts the count, and the catch-up periods run it on.
TEST(PlantNodeTest, RealTimeDeadFirmwareIsTimedOutWithinNPeriodsThroughALateWake) {
  const hil::config::Scenario s = Example2();
  PlantNodeOptions o = Options(s, 1.0);
  o.lockstep = false;
  Bench bench(s, o);
  const int64_t period_ns = 1'000'000;
  ASSERT_TRUE(StartRealTime(bench));
  for (int k = 0; k < 20; ++k) {
    bench.task.Poll();
    bench.task.TickRealTime(false);
    bench.node.Poll();
    bench.node.TickRealTime(bench.node.next_tick_ns());
  }
  ASSERT_EQ(bench.node.stats().safe_entries, 0u);
  const int64_t last = bench.node.stats().last_command_step;
  bench.node.Poll();  // the firmware is dead from here on
  bench.node.TickRealTime(bench.node.next_tick_ns() + 9 * period_ns);  // 10 periods late
  const uint32_t n = s.plant.supervision.timeout_periods;
  EXPECT_EQ(bench.node.stats().safe_entries, 1u);
  EXPECT_EQ(bench.node.stats().first_safe_step, last + static_cast<int64_t>(n))
      << "N periods after the last good Command, through the late wake";
}

// Real time with an injected latency (hil-plant --latency): each Command takes effect
// hold_s after its receipt, so the first torque comes that many periods later.
TEST(PlantNodeTest, RealTimeHoldAppliesEachCommandThatMuchLater) {
  const hil::config::Scenario s = Example2();
  auto first_torque_period = [&s](double hold_s) {
    PlantNodeOptions o = Options(s, 1.0);
    o.lockstep = false;
    o.hold_s = hold_s;
    Bench bench(s, o);
    EXPECT_TRUE(StartRealTime(bench));
    for (int k = 0; k < 20; ++k) {
      bench.task.Poll();
      bench.task.TickRealTime(false);
      bench.node.Poll();
      bench.node.TickRealTime(bench.node.next_tick_ns());
    }
    const auto& rows = bench.log.rows();
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (rows[k].tau_Nm != 0.0) return static_cast<int>(k);
    }
    return -1;
  };
  const int now = first_torque_period(0.0);
  ASSERT_GE(now, 0) << "the firmware's Commands move the plant";
  EXPECT_EQ(first_torque_period(3e-3), now + 3) << "3 ms at 1 kHz: three periods later";
}

TEST(PlantNodeTest, OtherProtocolVersionIsRefused) {
  const hil::config::Scenario s = Example2();
  Bench bench(s, Options(s, 1.0));
  bench.firmware_alive = false;
  protocol::FirmwareStatusMsg fs{};
  fs.task_state = protocol::TaskState::kInit;
  protocol::CanFrame f{};
  ASSERT_EQ(protocol::Encode(fs, 0, f), protocol::EncodeStatus::kOk);
  f.data[7] = static_cast<uint8_t>(protocol::kProtocolVersion + 1);  // the version byte
  f.data[0] = protocol::E2eCrc(protocol::kFirmwareStatusDataId, f);
  protocol::FirmwareStatusMsg back{};
  ASSERT_EQ(protocol::Decode(f, back), protocol::DecodeStatus::kOk);
  ASSERT_NE(back.protocol_version, protocol::kProtocolVersion) << "byte 7 carries the version";
  ASSERT_TRUE(bench.bus.a().Send(f));
  bench.RunToEnd(10);
  EXPECT_EQ(bench.node.status(), PlantRunStatus::kVersionMismatch);
}

TEST(PlantNodeTest, CommandBeforeAnyStateIsNeverApplied) {
  const hil::config::Scenario s = Example2();
  hil::plant::LockstepPlant plant(hil::plant::PlantConfigFor(s, 1e-3), 0, 0.0);
  protocol::CanFrame f{};
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{5.0, 1, 0, 0}, 0, f),
            protocol::EncodeStatus::kOk);
  EXPECT_FALSE(plant.Offer(f)) << "State 0 was never sent: nothing to answer";
  EXPECT_FALSE(plant.answered());
  const protocol::CanFrame state = plant.StateFrame();
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{2.0, 2, 0, 0, 0x5A}, 0, f),
            protocol::EncodeStatus::kOk);
  if (state.data[0] != 0x5A) {
    EXPECT_FALSE(plant.Offer(f)) << "echo right, digest wrong: answers no State sent";
  }
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{2.0, 2, 0, 0, state.data[0]}, 0, f),
            protocol::EncodeStatus::kOk);
  EXPECT_TRUE(plant.Offer(f));
  EXPECT_EQ(plant.command_Nm(), 2.0);
}

}  // namespace
