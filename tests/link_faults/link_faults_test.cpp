// Link supervision and faults, without vcan0: the E2E receive state
// machine, the Command binding and limit, the RunControl nonce, every
// single-bit flip of State, Command and RunControl detected, duplicates never
// applied twice, the seeded fault stage (repeatable, order-free, its shares),
// and hil-sim's closed loop with 10 % loss: repeats exactly, no waiting,
// never saturates, RMS within 3x of the fault-free run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "common/bus/memory_bus.hpp"
#include "common/config/law_config.hpp"
#include "common/model/link_faults.hpp"
#include "common/protocol/e2e.hpp"
#include "common/protocol/messages.hpp"
#include "firmware/app/control_task.hpp"
#include "hil_plant/emulator/lockstep_plant.hpp"
#include "hil_plant/sim/closed_loop.hpp"

namespace {

namespace protocol = hil::protocol;
namespace model = hil::model;
using protocol::CanFrame;
using protocol::DecodeStatus;
using protocol::E2eChecker;
using protocol::E2eResult;

hil::config::Scenario Load(const char* rel) {
  auto l = hil::config::LoadScenario(std::string(HIL_SOURCE_DIR) + "/" + rel);
  EXPECT_TRUE(l) << l.error.Message();
  return *l.value;
}

hil::app::ControlTaskConfig TaskConfigFor(const hil::config::Scenario& s) {
  hil::app::ControlTaskConfig tc;
  tc.law = hil::config::LawConfigFor(s.controller, 1e-3);
  tc.node_id = 0;
  return tc;
}

// RunControl start, lockstep, 1 ms, counter 0, with this run's nonce.
CanFrame StartFrame(uint16_t nonce) {
  CanFrame f{};
  EXPECT_EQ(protocol::Encode(protocol::RunControlMsg{protocol::RunCommand::kStartLockstep,
                                                     1000000, 0, nonce},
                             0, f),
            protocol::EncodeStatus::kOk);
  return f;
}

void Flip(CanFrame& f, unsigned bit) {
  f.data[bit / 8] = static_cast<uint8_t>(f.data[bit / 8] ^ (1U << (bit % 8)));
}

// ---------------------------------------------------------------------------
// The receive state machine.

TEST(E2eStateMachineTest, DefaultToleratesOneLostFrameNotTwo) {
  E2eChecker c;
  ASSERT_EQ(c.Check(DecodeStatus::kOk, 0, 0xA0), E2eResult::kOk);
  EXPECT_EQ(c.Check(DecodeStatus::kOk, 2, 0xA2), E2eResult::kOkSomeLost);  // 1 lost
  EXPECT_EQ(c.Check(DecodeStatus::kOk, 5, 0xA5), E2eResult::kWrongSequence);  // 2 lost
  EXPECT_EQ(c.counters().lost_frames, 1U);
}

TEST(E2eStateMachineTest, SameCounterOtherContentIsAConflictNotARepeat) {
  E2eChecker c;
  ASSERT_EQ(c.Check(DecodeStatus::kOk, 7, 0x11), E2eResult::kOk);
  EXPECT_EQ(c.Check(DecodeStatus::kOk, 7, 0x11), E2eResult::kRepeated);
  EXPECT_EQ(c.Check(DecodeStatus::kOk, 7, 0x12), E2eResult::kWrongSequence);
  EXPECT_EQ(c.Check(DecodeStatus::kOk, 8, 0x13), E2eResult::kOk) << "the real stream goes on";
}

TEST(E2eStateMachineTest, NoNewDataIsCountedAndIsNoRejection) {
  E2eChecker c;
  (void)c.NoNewData();
  (void)c.NoNewData();
  EXPECT_EQ(c.counters().Of(E2eResult::kNoNewData), 2U);
  EXPECT_EQ(c.counters().Rejected(), 0U);
  EXPECT_STREQ(protocol::ToString(E2eResult::kNoNewData), "no_new_data");
}

// ---------------------------------------------------------------------------
// Every single-bit flip is detected. The CRC is affine over GF(2): flipping
// bit i of the payload changes it by a syndrome s_i that does not depend on
// the payload. So "s_i != 0 for every i" (checked here for each data id, and
// the independence from the payload on random frames) proves every single-bit
// flip of every possible frame fails the CRC; flips of byte 0 change the CRC
// byte itself. The receivers are then checked on the flipped frames.

template <typename Msg>
void ExpectEveryBitFlipDetected(uint16_t data_id, const Msg& sample) {
  CanFrame zero{};
  zero.dlc = 8;
  for (unsigned bit = 8; bit < 64; ++bit) {
    CanFrame e = zero;
    Flip(e, bit);
    const uint8_t syndrome = protocol::E2eCrc(data_id, e) ^ protocol::E2eCrc(data_id, zero);
    ASSERT_NE(syndrome, 0) << "data id " << data_id << " bit " << bit;
    std::mt19937_64 rng(bit);
    for (int i = 0; i < 200; ++i) {
      CanFrame f{};
      f.dlc = 8;
      for (auto& b : f.data) b = static_cast<uint8_t>(rng());
      CanFrame g = f;
      Flip(g, bit);
      ASSERT_EQ(protocol::E2eCrc(data_id, g) ^ protocol::E2eCrc(data_id, f), syndrome);
    }
  }
  CanFrame good{};
  ASSERT_EQ(protocol::Encode(sample, 0, good), protocol::EncodeStatus::kOk);
  for (unsigned bit = 0; bit < 64; ++bit) {
    CanFrame bad = good;
    Flip(bad, bit);
    Msg out{};
    EXPECT_EQ(protocol::Decode(bad, out), DecodeStatus::kBadCrc) << "bit " << bit;
  }
}

TEST(BitFlipTest, EverySingleBitFlipOfStateCommandRunControlIsDetected) {
  ExpectEveryBitFlipDetected(protocol::kStateDataId, protocol::StateMsg{1.0, -2.0, 3});
  ExpectEveryBitFlipDetected(protocol::kCommandDataId,
                             protocol::CommandMsg{2.5, 4, 3, 0, 0x5C});
  ExpectEveryBitFlipDetected(
      protocol::kRunControlDataId,
      protocol::RunControlMsg{protocol::RunCommand::kStop, 1000000, 2, 0xBEEF});
}

// The plant never applies a flipped Command; the firmware never steps on a
// flipped State nor stops on a flipped RunControl stop.
TEST(BitFlipTest, ReceiversApplyNoFlippedFrame) {
  const hil::config::Scenario s = Load("scenarios/paper/example2_spsd.toml");
  for (unsigned bit = 0; bit < 64; ++bit) {
    hil::plant::LockstepPlant plant(hil::plant::PlantConfigFor(s, 1e-3), 0, 0.0);
    const CanFrame state = plant.StateFrame();
    CanFrame cmd{};
    ASSERT_EQ(protocol::Encode(protocol::CommandMsg{1.0, 1, 0, 0, state.data[0]}, 0, cmd),
              protocol::EncodeStatus::kOk);
    CanFrame bad = cmd;
    Flip(bad, bit);
    EXPECT_FALSE(plant.Offer(bad)) << "Command bit " << bit;
    EXPECT_TRUE(plant.Offer(cmd)) << "the good one still is";

    hil::bus::MemoryBus<8> bus;
    hil::app::ControlTask<double> task(TaskConfigFor(s), bus.a());
    ASSERT_TRUE(bus.b().Send(StartFrame(77)));
    CanFrame flipped_state = state;
    Flip(flipped_state, bit);
    ASSERT_TRUE(bus.b().Send(flipped_state));
    CanFrame stop{};
    ASSERT_EQ(protocol::Encode(protocol::RunControlMsg{protocol::RunCommand::kStop, 1000000, 1,
                                                       77},
                               0, stop),
              protocol::EncodeStatus::kOk);
    Flip(stop, bit);
    ASSERT_TRUE(bus.b().Send(stop));
    task.Poll();
    EXPECT_TRUE(task.started());
    EXPECT_FALSE(task.ServiceLockstep()) << "State bit " << bit << ": no step, no Command";
    EXPECT_EQ(task.counters().steps, 0U);
    EXPECT_FALSE(task.stop_requested()) << "RunControl bit " << bit;
  }
}

// ---------------------------------------------------------------------------
// Binding, limit, nonce.

TEST(BindingTest, CommandAnsweringNoSentStateIsNeverAppliedAndCounted) {
  const hil::config::Scenario s = Load("scenarios/paper/example2_spsd.toml");
  hil::plant::LockstepPlant plant(hil::plant::PlantConfigFor(s, 1e-3), 0, 0.0);
  const CanFrame state = plant.StateFrame();
  CanFrame f{};
  // Right echo, wrong digest; then wrong echo, right digest.
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{3.0, 1, 0, 0,
                                                  static_cast<uint8_t>(state.data[0] ^ 1)},
                             0, f),
            protocol::EncodeStatus::kOk);
  EXPECT_FALSE(plant.Offer(f));
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{3.0, 1, 5, 0, state.data[0]}, 0, f),
            protocol::EncodeStatus::kOk);
  EXPECT_FALSE(plant.Offer(f));
  EXPECT_EQ(plant.port_counters().commands_unbound, 2U);
  EXPECT_EQ(plant.port_counters().command_e2e.Of(E2eResult::kOk), 0U)
      << "unbound frames never reach the counter check";
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{3.0, 1, 0, 0, state.data[0]}, 0, f),
            protocol::EncodeStatus::kOk);
  EXPECT_TRUE(plant.Offer(f));
  EXPECT_EQ(plant.command_Nm(), 3.0);
}

TEST(BindingTest, CommandBeyondTheLimitIsRejectedCountedAndHeld) {
  hil::config::Scenario s = Load("scenarios/paper/example2_spsd.toml");
  s.plant.supervision.command_limit_Nm = 50.0;
  hil::plant::LockstepPlant plant(hil::plant::PlantConfigFor(s, 1e-3), 0, 0.0);
  const CanFrame state = plant.StateFrame();
  CanFrame f{};
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{618.5, 1, 0, 0, state.data[0]}, 0, f),
            protocol::EncodeStatus::kOk);
  EXPECT_FALSE(plant.Offer(f));
  EXPECT_TRUE(plant.ready()) << "the firmware's answer, refused: a period without a Command";
  EXPECT_EQ(plant.port_counters().commands_over_limit, 1U);
  const hil::plant::PeriodRecord rec = plant.Advance();
  EXPECT_EQ(rec.u_Nm, 0.0) << "618.5 N*m never applied";
  EXPECT_EQ(plant.commands_applied(), 0U);
}

TEST(NonceTest, StopWithAnotherRunsNonceDoesNotEndTheRun) {
  const hil::config::Scenario s = Load("scenarios/paper/example2_spsd.toml");
  hil::bus::MemoryBus<32> bus;
  hil::app::ControlTask<double> task(TaskConfigFor(s), bus.a());
  CanFrame f{};
  ASSERT_TRUE(bus.b().Send(StartFrame(0x4242)));
  // Forged stops: every counter, valid CRC, another nonce.
  for (uint8_t c = 0; c < 16; ++c) {
    ASSERT_EQ(protocol::Encode(protocol::RunControlMsg{protocol::RunCommand::kStop, 1000000, c,
                                                       0x1234},
                               0, f),
              protocol::EncodeStatus::kOk);
    ASSERT_TRUE(bus.b().Send(f));
  }
  task.Poll();
  EXPECT_TRUE(task.started());
  EXPECT_FALSE(task.stop_requested());
  EXPECT_EQ(task.counters().stops_unbound, 16U);
  ASSERT_EQ(protocol::Encode(protocol::RunControlMsg{protocol::RunCommand::kStop, 1000000, 1,
                                                     0x4242},
                             0, f),
            protocol::EncodeStatus::kOk);
  ASSERT_TRUE(bus.b().Send(f));
  task.Poll();
  EXPECT_TRUE(task.stop_requested()) << "the run's own stop ends it";
}

// Before the start, RunControl frames other than the start expected (its mode
// and period) are refused and never reach the E2E counter check: a flood on
// the RunControl id let a random start (period 268 ms) through, and the
// firmware gave up on its plant; a forged frame moving the counter reference
// could also make the real start look out of sequence.
TEST(NonceTest, BeforeTheStartOnlyTheExpectedStartStartsTheTask) {
  const hil::config::Scenario s = Load("scenarios/paper/example2_spsd.toml");
  hil::bus::MemoryBus<64> bus;
  hil::app::ControlTaskConfig config = TaskConfigFor(s);
  config.expected_start = protocol::RunCommand::kStartLockstep;
  config.expected_period_ns = 1000000;
  hil::app::ControlTask<double> task(config, bus.a());
  CanFrame f{};
  const auto send = [&](protocol::RunCommand cmd, uint32_t period_ns, uint8_t counter) {
    ASSERT_EQ(protocol::Encode(protocol::RunControlMsg{cmd, period_ns, counter, 0x77}, 0, f),
              protocol::EncodeStatus::kOk);
    ASSERT_TRUE(bus.b().Send(f));
  };
  send(protocol::RunCommand::kStartLockstep, 268049646, 9);  // another period
  send(protocol::RunCommand::kStartRealTime, 1000000, 10);   // another mode
  send(protocol::RunCommand::kStop, 1000000, 11);            // a stop before any start
  task.Poll();
  EXPECT_FALSE(task.started());
  EXPECT_EQ(task.counters().starts_refused, 3U);
  EXPECT_EQ(task.refused_start().command, protocol::RunCommand::kStop);
  EXPECT_EQ(task.counters().control_e2e.Of(E2eResult::kOk), 0U) << "none reached the check";
  // The real start, whatever counter the refused ones carried (here 0 after 11:
  // a jump that the check would have refused had 11 been its reference).
  send(protocol::RunCommand::kStartLockstep, 1000000, 0);
  task.Poll();
  EXPECT_TRUE(task.started());
  EXPECT_EQ(task.announced_period_ns(), 1000000U);
}

// ---------------------------------------------------------------------------
// The seeded fault stage.

TEST(FaultStageTest, FateIsAPureFunctionOfSeedDirectionAndPeriod) {
  model::BusFaultConfig c;
  c.seed = 42;
  c.loss_share = 0.1;
  c.corrupt_share = 0.05;
  c.duplicate_share = 0.05;
  for (uint64_t k = 0; k < 1000; ++k) {
    const model::FrameFate a = model::FateOf(c, model::LinkDirection::kState, k, 1e-3 * k);
    const model::FrameFate b = model::FateOf(c, model::LinkDirection::kState, k, 1e-3 * k);
    ASSERT_EQ(a.lost, b.lost);
    ASSERT_EQ(a.corrupt, b.corrupt);
    ASSERT_EQ(a.flip_bit, b.flip_bit);
    ASSERT_EQ(a.duplicate, b.duplicate);
  }
  int same = 0;
  model::BusFaultConfig other = c;
  other.seed = 43;
  for (uint64_t k = 0; k < 1000; ++k) {
    same += model::FateOf(c, model::LinkDirection::kState, k, 0).lost ==
            model::FateOf(other, model::LinkDirection::kState, k, 0).lost;
  }
  EXPECT_LT(same, 1000) << "another seed loses other frames";
}

TEST(FaultStageTest, SharesBurstsAndOutageAreWhatTheyAreConfigured) {
  model::BusFaultConfig c;
  c.seed = 7;
  c.loss_share = 0.1;
  const int n = 200000;
  int lost_state = 0, lost_command = 0, both = 0;
  for (int k = 0; k < n; ++k) {
    const bool s = model::FateOf(c, model::LinkDirection::kState, k, 0).lost;
    const bool m = model::FateOf(c, model::LinkDirection::kCommand, k, 0).lost;
    lost_state += s;
    lost_command += m;
    both += s && m;
  }
  EXPECT_NEAR(lost_state / double(n), 0.1, 0.005);
  EXPECT_NEAR(lost_command / double(n), 0.1, 0.005);
  EXPECT_NEAR(both / double(n), 0.01, 0.002) << "the two directions are independent";

  model::BusFaultConfig b;
  b.burst_share = 0.05;
  b.burst_periods = 20;
  int bursts = 0;
  for (int k = 0; k < n; k += 20) {
    const bool first = model::FateOf(b, model::LinkDirection::kState, k, 0).lost;
    for (int j = 1; j < 20; ++j) {
      ASSERT_EQ(model::FateOf(b, model::LinkDirection::kState, k + j, 0).lost, first);
    }
    bursts += first;
  }
  EXPECT_NEAR(bursts / (n / 20.0), 0.05, 0.01);

  model::BusFaultConfig o;
  o.outage_start_s = 3.0;
  o.outage_s = 0.1;
  EXPECT_FALSE(model::FateOf(o, model::LinkDirection::kState, 2999, 2.999).lost);
  EXPECT_TRUE(model::FateOf(o, model::LinkDirection::kCommand, 3000, 3.0).lost);
  EXPECT_TRUE(model::FateOf(o, model::LinkDirection::kState, 3099, 3.099).lost);
  EXPECT_FALSE(model::FateOf(o, model::LinkDirection::kState, 3100, 3.1).lost);
}

// ---------------------------------------------------------------------------
// hil-sim's closed loop through the stage.

struct SimRun {
  hil::plant::RunMetrics metrics;
  hil::plant::RunLog log;
  bool ok = false;
};

void RunSim(const hil::config::Scenario& s, double duration_s, SimRun& r) {
  hil::plant::SimOptions o = hil::plant::OptionsFrom(s.controller.run);
  o.duration_s = duration_s;
  r.ok = hil::plant::RunClosedLoop<double>(s, o, r.metrics, &r.log);
}

bool SameLog(const SimRun& a, const SimRun& b) {
  if (a.log.rows().size() != b.log.rows().size()) return false;
  return std::memcmp(a.log.rows().data(), b.log.rows().data(),
                     a.log.rows().size() * sizeof(hil::plant::LogRow)) == 0;
}

// 10 s of `faulty` twice and of `clean` once: the seeded stage repeats
// exactly, changes the run, keeps RMS x̄ after 5 s within 3x of fault-free
// and saturates in at most `max_saturated` of the periods.
void ExpectRepeatsWithin3xOfFaultFree(const hil::config::Scenario& faulty,
                                      const hil::config::Scenario& clean, const char* what,
                                      SimRun& a, SimRun& c, double max_saturated = 0.0) {
  SimRun b;
  RunSim(faulty, 10.0, a);
  RunSim(faulty, 10.0, b);
  RunSim(clean, 10.0, c);
  ASSERT_TRUE(a.ok && b.ok && c.ok) << what << ": no period waited for a frame the stage kept";
  EXPECT_TRUE(SameLog(a, b)) << what << ": the seeded stage repeats exactly";
  EXPECT_FALSE(SameLog(a, c)) << what << ": and it did something";
  const auto ma = a.metrics.Summary(), mc = c.metrics.Summary();
  ASSERT_TRUE(ma.rms_error_after_5s_rad && mc.rms_error_after_5s_rad);
  const double ratio = *ma.rms_error_after_5s_rad / *mc.rms_error_after_5s_rad;
  std::printf("%s: RMS after 5 s %.4e rad vs %.4e fault-free (%.2fx), saturated %.4f\n", what,
              *ma.rms_error_after_5s_rad, *mc.rms_error_after_5s_rad, ratio,
              *ma.saturated_fraction);
  EXPECT_LE(ratio, 3.0) << what;
  EXPECT_LE(*ma.saturated_fraction, max_saturated) << what << ": saturated share";
}

TEST(FaultStageClosedLoopTest, TenPercentLossRepeatsExactlyAndStaysWithin3xOfFaultFree) {
  const hil::config::Scenario lossy = Load("scenarios/variants/example2_spsd_loss10.toml");
  hil::config::Scenario clean = lossy;
  clean.plant.bus_faults = model::BusFaultConfig{};
  SimRun a, c;
  ExpectRepeatsWithin3xOfFaultFree(lossy, clean, "10 % loss", a, c);
  std::size_t safe = 0;
  for (const auto& row : a.log.rows()) safe += row.plant_safe;
  EXPECT_GT(safe, 0U) << "runs of >= 3 periods without a Command happen at 10 % loss";
  for (const auto& row : c.log.rows()) ASSERT_FALSE(row.plant_safe);
}

TEST(FaultStageClosedLoopTest, DuplicatesAreNeverAppliedTwiceAndCorruptionIsALostPeriod) {
  hil::config::Scenario s = Load("scenarios/paper/example2_spsd.toml");
  hil::config::Scenario dup = s;
  dup.plant.bus_faults.duplicate_share = 1.0;  // every State and Command twice
  SimRun clean, twice;
  RunSim(s, 2.0, clean);
  RunSim(dup, 2.0, twice);
  ASSERT_TRUE(clean.ok && twice.ok);
  EXPECT_TRUE(SameLog(clean, twice)) << "a duplicate changes nothing: never applied twice";

  // The lockstep stepper directly: a duplicated Command counts as a repeat.
  hil::plant::LockstepPlant plant(hil::plant::PlantConfigFor(dup, 1e-3), 0, 0.0);
  const hil::plant::StateOut out = plant.StateFrames();
  EXPECT_EQ(out.copies, 2);
  CanFrame f{};
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{1.0, 1, 0, 0, out.frame.data[0]}, 0, f),
            protocol::EncodeStatus::kOk);
  EXPECT_TRUE(plant.Offer(f));
  EXPECT_EQ(plant.port_counters().command_e2e.Of(E2eResult::kRepeated), 1U);
  (void)plant.Advance();
  EXPECT_EQ(plant.commands_applied(), 1U);

  hil::config::Scenario bad = s;
  bad.plant.bus_faults.corrupt_share = 0.2;
  bad.plant.bus_faults.seed = 5;
  SimRun corrupt;
  RunSim(bad, 2.0, corrupt);
  ASSERT_TRUE(corrupt.ok) << "a corrupted frame is a period without fresh data, no waiting";
  EXPECT_FALSE(SameLog(clean, corrupt));
}

// Reordering: a held-back frame arrives after its successor. The firmware
// never steps on the older State after the newer one, the plant never applies
// the older Command after the newer one: each is a period without fresh
// data, and the run repeats exactly and stays close to fault-free.
TEST(FaultStageClosedLoopTest, ReorderedFramesAreNeverAppliedOutOfOrderAndRepeatExactly) {
  hil::config::Scenario s = Load("scenarios/paper/example2_spsd.toml");
  hil::config::Scenario re = s;
  re.plant.bus_faults.reorder_share = 0.1;
  re.plant.bus_faults.seed = 9;
  SimRun a, clean;
  // A held-back Command is a period without one, as a lost one; 10 % of
  // each direction (seed 9) saturates 2 of 10^4 periods (peak |u| 12.13 N·m
  // against T = 12 N·m).
  ExpectRepeatsWithin3xOfFaultFree(re, s, "10 % reordered", a, clean, 1e-3);

  // The stepper directly: State 0 held back goes out after State 1, and a
  // Command for State 0 then is stale, never applied. (A seed whose stage
  // holds State 0 back and delivers State 1.)
  hil::config::Scenario half = s;
  half.plant.bus_faults.reorder_share = 0.5;
  const auto fate = [&half](uint64_t k) {
    return model::FateOf(half.plant.bus_faults, model::LinkDirection::kState, k, 1e-3 * k);
  };
  while (!(fate(0).reordered && !fate(1).reordered && !fate(1).lost && !fate(1).corrupt)) {
    ++half.plant.bus_faults.seed;
  }
  hil::plant::LockstepPlant plant(hil::plant::PlantConfigFor(half, 1e-3), 0, 0.0);
  const hil::plant::StateOut s0 = plant.StateFrames();
  EXPECT_EQ(s0.copies, 0) << "held back";
  EXPECT_FALSE(s0.has_late);
  EXPECT_TRUE(plant.ready()) << "decided at once: the firmware cannot answer State 0 in time";
  (void)plant.Advance();
  const hil::plant::StateOut s1 = plant.StateFrames();
  EXPECT_GE(s1.copies, 1);
  ASSERT_TRUE(s1.has_late) << "State 0 follows State 1";
  EXPECT_EQ(s1.late.data, s0.frame.data);
  CanFrame f{};
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{1.0, 1, 0, 0, s0.frame.data[0]}, 0, f),
            protocol::EncodeStatus::kOk);
  EXPECT_FALSE(plant.Offer(f)) << "an answer to State 0 during period 1 is stale";
  EXPECT_GE(plant.commands_stale(), 1U);
  ASSERT_EQ(protocol::Encode(protocol::CommandMsg{2.0, 2, 1, 0, s1.frame.data[0]}, 0, f),
            protocol::EncodeStatus::kOk);
  (void)plant.Offer(f);  // State 1's answer: applied unless the stage takes it
  (void)plant.Advance();
  EXPECT_LE(plant.commands_applied(), 1U) << "never the answer to State 0";
}

// A sensor without a valid reading (NaN) for 50 ms: the State says
// NotAvailable, the firmware steps on none of them (answers u = 0 from its
// safe state) and recovers; the log keeps the truth.
TEST(FaultStageClosedLoopTest, NanSensorIsNotAvailableNeverSteppedOnAndRecovered) {
  hil::config::Scenario s = Load("scenarios/paper/example2_spsd.toml");
  hil::config::Scenario nan = s;
  nan.plant.sensor.nan_from_s = 6.0;
  nan.plant.sensor.nan_s = 0.05;
  SimRun clean, r;
  RunSim(s, 10.0, clean);
  RunSim(nan, 10.0, r);
  ASSERT_TRUE(clean.ok && r.ok);
  std::size_t zero_u = 0, finite = 0;
  for (const auto& row : r.log.rows()) {
    finite += std::isfinite(row.x_rad) && std::isfinite(row.xdot_rad_s);
    if (row.t_s >= 6.0 && row.t_s < 6.05 - 1e-9) {
      EXPECT_EQ(row.u_Nm, 0.0) << "t = " << row.t_s << ": no step on a NotAvailable reading";
      zero_u += row.u_Nm == 0.0;
    }
  }
  EXPECT_EQ(zero_u, 50U);
  EXPECT_EQ(finite, r.log.rows().size()) << "the log keeps the truth";
  const auto m = r.metrics.Summary(), mc = clean.metrics.Summary();
  ASSERT_TRUE(m.rms_error_after_5s_rad && mc.rms_error_after_5s_rad);
  EXPECT_LE(*m.rms_error_after_5s_rad, 3.0 * *mc.rms_error_after_5s_rad) << "recovered";
  const auto& last = r.log.rows().back();
  const auto& last_clean = clean.log.rows().back();
  EXPECT_NEAR(last.x_rad, last_clean.x_rad, 0.05) << "back on the reference after 4 s";
}

// Live fault injection by CAN frame: a FaultInject with mode 2 sets the
// stage's loss share from the next frame on; mode 0 clears it.
TEST(FaultStageClosedLoopTest, LiveLinkLossFrameSetsAndClearsTheStagesLossShare) {
  hil::config::Scenario s = Load("scenarios/paper/example2_spsd.toml");
  hil::plant::LockstepPlant plant(hil::plant::PlantConfigFor(s, 1e-3), 0, 0.0);
  ASSERT_FALSE(plant.emulator().bus_faults().active());
  CanFrame f{};
  ASSERT_EQ(protocol::Encode(
                protocol::FaultInjectMsg{protocol::FaultMode::kOverrideLinkLoss, 1.0, 1, 1.0}, 0,
                f),
            protocol::EncodeStatus::kOk);
  (void)plant.Offer(f);
  EXPECT_TRUE(plant.emulator().link_loss_override_active());
  EXPECT_EQ(plant.emulator().bus_faults().loss_share, 1.0);
  const hil::plant::StateOut lost = plant.StateFrames();
  EXPECT_EQ(lost.copies, 0) << "loss share 1: every State lost";
  EXPECT_TRUE(plant.ready());
  (void)plant.Advance();
  ASSERT_EQ(protocol::Encode(
                protocol::FaultInjectMsg{protocol::FaultMode::kFollowSchedule, 1.0, 2, 0.0}, 0,
                f),
            protocol::EncodeStatus::kOk);
  (void)plant.Offer(f);
  EXPECT_FALSE(plant.emulator().link_loss_override_active());
  EXPECT_FALSE(plant.emulator().bus_faults().active()) << "back to the scenario's (none)";
  EXPECT_EQ(plant.StateFrames().copies, 1);
}

TEST(FaultStageClosedLoopTest, SupervisionDampingBoundsTheDrivesOwnTorque) {
  hil::config::Scenario s = Load("scenarios/variants/example2_spsd_loss10.toml");
  s.plant.supervision.reaction = model::SupervisionReaction::kDamping;
  s.plant.supervision.timeout_periods = 2;
  s.plant.supervision.max_torque_Nm = 0.5;
  SimRun r;
  RunSim(s, 5.0, r);
  ASSERT_TRUE(r.ok);
  std::size_t safe = 0;
  for (const auto& row : r.log.rows()) {
    if (!row.plant_safe) continue;
    ++safe;
    ASSERT_LE(std::fabs(row.tau_Nm), 0.5 + 1e-12);
    ASSERT_EQ(row.u_Nm, model::SafeReactionTorque(s.plant.supervision, row.xdot_rad_s))
        << "the drive's damping torque from its own velocity";
  }
  EXPECT_GT(safe, 0U);
}

}  // namespace

namespace {

TEST(BindingTest, RealTimeAnsweredStateAndOlderOnesAreNoLongerAnswerable) {
  hil::plant::PlantPort port(0);
  for (uint8_t c = 0; c < 16; ++c) port.NoteStateSent(c, static_cast<uint8_t>(0x40 + c), false);
  // newest = 15; the Command for State 9 was applied: 9 and older (.., 0) go.
  port.ForgetUpTo(9);
  for (uint8_t c = 0; c < 16; ++c) {
    hil::protocol::CommandMsg m{};
    m.echo_counter = c;
    m.state_digest = static_cast<uint8_t>(0x40 + c);
    EXPECT_EQ(port.IsBound(m), c > 9) << "State " << int(c);
  }
}

}  // namespace

namespace {

// The new scenario keys are validated on load, the error naming file, key, reason.
std::string ErrorFor(const std::string& extra) {
  std::ifstream in(std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example2_spsd.toml");
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::string path = ::testing::TempDir() + "/link_faults_scenario.toml";
  std::ofstream(path) << text << "\n" << extra << "\n";
  const auto l = hil::config::LoadScenario(path);
  return l ? std::string("ok") : l.error.key + ": " + l.error.reason;
}

TEST(LinkFaultConfigTest, BadValuesNameTheirKey) {
  EXPECT_EQ(ErrorFor("[e2e]\nmax_counter_gap = 2"), "ok");
  EXPECT_EQ(ErrorFor("[supervision]\nreaction = \"damping\"\nmax_torque_Nm = 2.0"), "ok");
  EXPECT_NE(ErrorFor("[e2e]\nmax_counter_gap = 15").find("max_counter_gap"), std::string::npos);
  EXPECT_NE(ErrorFor("[supervision]\nreaction = \"coast\"").find("supervision.reaction"),
            std::string::npos);
  EXPECT_NE(ErrorFor("[supervision]\ntimeout_periods = 0").find("timeout_periods"),
            std::string::npos);
  EXPECT_NE(ErrorFor("[supervision]\nmax_torque_Nm = 50").find("max_torque_Nm"),
            std::string::npos);
  EXPECT_NE(ErrorFor("[supervision]\ntimeout = 3").find("supervision.timeout"),
            std::string::npos);
  // [fault] of the base scenario is extended in place through dotted tables.
  EXPECT_NE(ErrorFor("[fault.bus]\nloss_share = 1.5").find("fault.bus.loss_share"),
            std::string::npos);
  EXPECT_NE(ErrorFor("[fault.bus]\nseed = 1.5").find("fault.bus.seed"), std::string::npos);
  EXPECT_NE(ErrorFor("[fault.bus]\nlose = 0.1").find("fault.bus.lose"), std::string::npos);
  EXPECT_NE(ErrorFor("[fault.sensor]\nspike_rad = 1e9").find("fault.sensor.spike_rad"),
            std::string::npos);
  EXPECT_NE(ErrorFor("[fault.bus]\nreorder_share = -0.1").find("fault.bus.reorder_share"),
            std::string::npos);
  EXPECT_NE(ErrorFor("[fault.sensor]\nnan_s = -1").find("fault.sensor.nan_s"),
            std::string::npos);
  EXPECT_EQ(ErrorFor("[fault.bus]\nreorder_share = 0.2\n[fault.sensor]\nnan_from_s = 2.0\n"
                     "nan_s = 0.01"),
            "ok");
}

TEST(LinkFaultConfigTest, TheVariantLoadsWithItsFaultsAndSupervision) {
  const hil::config::Scenario s = Load("scenarios/variants/example2_spsd_loss10.toml");
  EXPECT_EQ(s.plant.bus_faults.seed, 42U);
  EXPECT_EQ(s.plant.bus_faults.loss_share, 0.10);
  EXPECT_TRUE(s.plant.bus_faults.active());
  EXPECT_EQ(s.plant.supervision.timeout_periods, 3U);
  EXPECT_EQ(s.plant.supervision.reaction, model::SupervisionReaction::kTorqueOff);
  EXPECT_EQ(s.plant.supervision.command_limit_Nm, 120.0);
  EXPECT_EQ(s.controller.e2e.max_counter_gap, 2);
  EXPECT_EQ(s.plant.schedule.ValueAt(20.0), 0.5) << "the delta schedule is kept";
  const auto fw = hil::config::LoadControllerSide(std::string(HIL_SOURCE_DIR) +
                                                  "/scenarios/variants/example2_spsd_loss10.toml");
  ASSERT_TRUE(fw) << fw.error.Message();
  EXPECT_EQ(fw.value->e2e.max_counter_gap, 2) << "the firmware reads [e2e] too";
}

}  // namespace
