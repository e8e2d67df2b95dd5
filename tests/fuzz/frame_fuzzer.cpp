// libFuzzer harness: the frame decoders, the E2E receive state machine, and
// the firmware's ControlTask in a lockstep loop with the plant's
// LockstepPlant (PlantPort: Command binding, limit), fed decoded frames and
// anything else the input says, on both directions of a MemoryBus.
//
// The input is a program of small operations (FuzzInput): inject a raw frame
// or an encoded one (State, RunControl, Command, FaultInject, any field
// values) toward the firmware or the plant, flip one bit of the last honest
// frame, run one lockstep period, one real-time tick or one event-triggered
// ServeState. Its first byte picks the scenario (SP-SD, Z00, PD, SP-SD with
// [fault.bus] loss, SP-SD compensated) and the scalar (double, float, Q16).
//
// Besides no crash, no sanitizer report and no hang, it checks after every
// operation what must hold whatever came over the bus:
//  - a frame decodes kOk only with its message's id, DLC and CRC; decoded
//    values are finite and in range; decode → encode → decode is the same
//    message (the same bytes for State, Command and RunControl);
//  - every single-bit flip of an honest frame fails every decoder;
//  - the E2E checker accepts only the next counters within the gap and
//    counts every frame once;
//  - the task steps only on States it validated, sends only valid Commands
//    and FirmwareStatus frames with a finite u, u = 0 when flagged safe, and
//    stops only a run it started;
//  - the plant holds a finite command within the scenario's limit.
#include <bitset>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "common/bus/memory_bus.hpp"
#include "common/config/law_config.hpp"
#include "common/config/scenario.hpp"
#include "common/fixed/fixed_scalar_math.hpp"
#include "common/protocol/e2e.hpp"
#include "common/protocol/messages.hpp"
#include "firmware/app/control_task.hpp"
#include "hil_plant/emulator/lockstep_plant.hpp"
#include "hil_plant/run/run_plan.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace hil::fuzz {
namespace {

using protocol::CanFrame;
using protocol::DecodeStatus;
using protocol::E2eResult;
using protocol::MessageId;

constexpr uint8_t kNode = 0;  // the scenarios' run.node_id
constexpr const char* kScenarios[] = {
    "/scenarios/paper/example2_spsd.toml",      "/scenarios/paper/example2_z00.toml",
    "/scenarios/variants/example2_pd.toml",     "/scenarios/variants/example2_spsd_loss10.toml",
    "/scenarios/variants/example2_spsd_compensated.toml",
};
constexpr std::size_t kScenarioCount = sizeof kScenarios / sizeof kScenarios[0];

struct Loaded {
  config::Scenario scenario;
  bool ok = false;
};
Loaded g_scenarios[kScenarioCount];

void LoadScenarios() {
  for (std::size_t i = 0; i < kScenarioCount; ++i) {
    auto r = config::LoadScenario(std::string(HIL_SOURCE_DIR) + kScenarios[i]);
    if (!r) {
      std::fprintf(stderr, "frame_fuzzer: %s\n", r.error.Message().c_str());
      std::abort();
    }
    g_scenarios[i].scenario = *r.value;
    g_scenarios[i].ok = true;
  }
}

// --- decoders ----------------------------------------------------------------

template <typename Msg>
bool SameMessage(const Msg& a, const Msg& b) {
  CanFrame fa{}, fb{};
  (void)protocol::Encode(a, kNode, fa);
  (void)protocol::Encode(b, kNode, fb);
  return fa.dlc == fb.dlc && std::memcmp(fa.data.data(), fb.data.data(), fa.dlc) == 0;
}

bool Finite(const protocol::StateMsg& m) {
  return std::isfinite(m.position_rad) && std::isfinite(m.velocity_rad_s);
}
bool Finite(const protocol::CommandMsg& m) { return std::isfinite(m.u_Nm); }
bool Finite(const protocol::FaultInjectMsg& m) {
  return std::isfinite(m.delta) && m.delta > 0.0 && m.delta <= 1.0;
}
template <typename Msg>
bool Finite(const Msg& /*m*/) {
  return true;
}

template <typename Msg>
constexpr bool kSameBytes = std::is_same_v<Msg, protocol::StateMsg> ||
                            std::is_same_v<Msg, protocol::CommandMsg> ||
                            std::is_same_v<Msg, protocol::RunControlMsg>;

/// 1 when `frame` decodes as Msg (and that decode is backed by id, DLC, CRC).
template <typename Msg>
int CheckDecodeAs(const CanFrame& frame) {
  Msg msg{};
  if (protocol::Decode(frame, msg) != DecodeStatus::kOk) return 0;
  const protocol::MessageInfo* info = protocol::FindMessage(frame.id);
  HIL_FUZZ_CHECK(info != nullptr);
  HIL_FUZZ_CHECK(frame.dlc == info->dlc);
  HIL_FUZZ_CHECK(protocol::E2eCrcMatches(info->data_id, frame));
  HIL_FUZZ_CHECK(Finite(msg));
  CanFrame again{};
  const protocol::EncodeStatus es = protocol::Encode(msg, protocol::NodeIdOf(frame.id), again);
  HIL_FUZZ_CHECK(es == protocol::EncodeStatus::kOk);
  HIL_FUZZ_CHECK(again.id == frame.id && again.dlc == frame.dlc);
  if constexpr (kSameBytes<Msg>) {
    HIL_FUZZ_CHECK(std::memcmp(again.data.data(), frame.data.data(), frame.dlc) == 0);
  }
  Msg twice{};
  HIL_FUZZ_CHECK(protocol::Decode(again, twice) == DecodeStatus::kOk);
  HIL_FUZZ_CHECK(SameMessage(msg, twice));
  return 1;
}

/// How many decoders accept `frame` (at most one may).
int CheckDecoders(const CanFrame& frame) {
  const int n = CheckDecodeAs<protocol::StateMsg>(frame) + CheckDecodeAs<protocol::CommandMsg>(frame) +
                CheckDecodeAs<protocol::FaultInjectMsg>(frame) +
                CheckDecodeAs<protocol::RunControlMsg>(frame) +
                CheckDecodeAs<protocol::PlantStatusMsg>(frame) +
                CheckDecodeAs<protocol::FirmwareStatusMsg>(frame);
  HIL_FUZZ_CHECK(n <= 1);
  return n;
}

// --- the E2E receive state machine, on every frame toward the firmware --------

class E2eModel {
 public:
  explicit E2eModel(uint8_t gap) : checker_(protocol::E2eChecker::Config{gap}), gap_(gap) {}

  void Check(const CanFrame& f) {
    protocol::StateMsg s{};
    const DecodeStatus st = protocol::Decode(f, s);
    const bool had_last = checker_.has_last_counter();
    const uint8_t last = checker_.last_counter();
    const E2eResult r = checker_.Check(st, f);
    ++checks_;
    if (st != DecodeStatus::kOk) {
      HIL_FUZZ_CHECK(r == protocol::ToE2eResult(st));
      HIL_FUZZ_CHECK(protocol::IsRejected(r));
    } else if (protocol::IsNewData(r)) {
      HIL_FUZZ_CHECK(checker_.last_counter() == s.counter);
      if (had_last) {
        const uint8_t d = protocol::CounterDelta(last, s.counter);
        if (d >= 1 && d <= gap_) {
          HIL_FUZZ_CHECK((d == 1) == (r == E2eResult::kOk));
        } else {
          // Resynchronised: only right after an out-of-sequence frame whose
          // count this one continues.
          HIL_FUZZ_CHECK(have_candidate_ && s.counter == protocol::NextCounter(candidate_));
          HIL_FUZZ_CHECK(r == E2eResult::kOk);
        }
      }
      have_candidate_ = false;
    } else if (r == E2eResult::kRepeated) {
      HIL_FUZZ_CHECK(had_last && last == s.counter && f.data[0] == digest_);
    } else {
      HIL_FUZZ_CHECK(r == E2eResult::kWrongSequence);
      const uint8_t d = protocol::CounterDelta(last, s.counter);
      HIL_FUZZ_CHECK(had_last && (d == 0 || d > gap_));
      if (d > gap_) {
        candidate_ = s.counter;
        have_candidate_ = true;
      }
    }
    if (protocol::IsNewData(r)) digest_ = f.data[0];
    uint64_t sum = 0;
    for (uint32_t n : checker_.counters().by_result) sum += n;
    HIL_FUZZ_CHECK(sum == checks_);
  }

 private:
  protocol::E2eChecker checker_;
  uint8_t gap_;
  uint64_t checks_ = 0;
  uint8_t digest_ = 0;  // CRC byte of the last accepted frame
  uint8_t candidate_ = 0;
  bool have_candidate_ = false;
};

// --- the loop ------------------------------------------------------------------

uint32_t IdFrom(FuzzInput& in) {
  const uint8_t how = in.U8();
  static constexpr MessageId kIds[] = {MessageId::kState,       MessageId::kCommand,
                                       MessageId::kFaultInject, MessageId::kRunControl,
                                       MessageId::kPlantStatus, MessageId::kFirmwareStatus};
  if (how < 224) {
    // Mostly the protocol's ids, for our node or another.
    const uint8_t node = (how & 0x10U) ? static_cast<uint8_t>(how & 0x0FU) : kNode;
    return protocol::MakeCanId(kIds[how % 6], node);
  }
  return in.U16() & 0x7FFU;  // any 11-bit id (unrelated ids, other messages)
}

CanFrame RawFrom(FuzzInput& in) {
  CanFrame f{};
  f.id = IdFrom(in);
  const uint8_t dlc = in.U8();
  f.dlc = dlc < 240 ? static_cast<uint8_t>(dlc % 9) : dlc;  // mostly 0..8, sometimes more
  for (auto& b : f.data) b = in.U8();
  return f;
}

// A value around the plant's range, sometimes far out (the encoder clamps).
double PhysicalFrom(FuzzInput& in, double scale) {
  const int32_t raw = in.I32();
  return static_cast<double>(raw) / scale;
}

template <typename S>
class Loop {
 public:
  Loop(const config::Scenario& s, FuzzInput& in)
      : in_(in),
        task_(TaskConfig(s), bus_.a()),
        plant_(plant::PlantConfigFor(s, s.controller.run.period_s()), kNode,
               s.controller.run.command_latency_s),
        e2e_(static_cast<uint8_t>(s.controller.e2e.max_counter_gap)),
        limit_Nm_(s.plant.supervision.command_limit_Nm) {}

  void Run() {
    while (!in_.done()) {
      switch (in_.U8() % 10) {
        case 0: ToFirmware(RawFrom(in_), false); break;
        case 1: ToFirmware(EncodedState(), true); break;
        case 2: ToFirmware(EncodedRunControl(), true); break;
        case 3: ToPlant(RawFrom(in_), false); break;
        case 4: ToPlant(EncodedCommand(), true); break;
        case 5: ToPlant(EncodedFaultInject(), true); break;
        case 6: FlipLastHonest(); break;
        case 7: LockstepPeriods(1 + in_.U8() % 8); break;
        case 8: StartHonestly(); break;
        default: Service(); break;
      }
      DrainFirmwareOutput();
      CheckTask();
    }
    if (std::getenv("HIL_FUZZ_VERBOSE") != nullptr) {
      const app::TaskCounters& c = task_.counters();
      std::fprintf(stderr,
                   "frame_fuzzer: %llu steps on %llu States, %llu Commands sent, plant: %llu "
                   "periods, %llu Commands applied, %llu rejected; firmware stop %d\n",
                   static_cast<unsigned long long>(c.steps),
                   static_cast<unsigned long long>(c.states_received),
                   static_cast<unsigned long long>(c.commands_sent),
                   static_cast<unsigned long long>(plant_.step()),
                   static_cast<unsigned long long>(plant_.commands_applied()),
                   static_cast<unsigned long long>(plant_.port_counters().rejected()),
                   task_.stop_requested() ? 1 : 0);
    }
  }

 private:
  static app::ControlTaskConfig TaskConfig(const config::Scenario& s) {
    app::ControlTaskConfig c;
    c.law = config::LawConfigFor(s.controller, s.controller.run.period_s());
    c.node_id = kNode;
    c.max_counter_gap = static_cast<uint8_t>(s.controller.e2e.max_counter_gap);
    c.status_every = 7;
    return c;
  }

  CanFrame EncodedState() {
    protocol::StateMsg m{};
    m.position_rad = PhysicalFrom(in_, in_.Bit() ? protocol::kPositionScale : 1e3);
    m.velocity_rad_s = PhysicalFrom(in_, protocol::kVelocityScale);
    m.counter = in_.U8();
    CanFrame f{};
    (void)protocol::Encode(m, kNode, f);
    return f;
  }
  CanFrame EncodedRunControl() {
    protocol::RunControlMsg m{};
    m.command = static_cast<protocol::RunCommand>(in_.U8() % 5);
    m.period_ns = in_.Bit() ? 1000000U : in_.U32();
    m.counter = in_.U8();
    m.run_nonce = in_.Bit() ? task_.run_nonce() : in_.U16();
    CanFrame f{};
    (void)protocol::Encode(m, kNode, f);
    return f;
  }
  CanFrame EncodedCommand() {
    protocol::CommandMsg m{};
    m.u_Nm = PhysicalFrom(in_, in_.Bit() ? protocol::kTorqueScale : 1e3);
    m.counter = in_.U8();
    m.echo_counter = in_.U8();
    m.flags = in_.U8();
    m.state_digest = in_.U8();
    CanFrame f{};
    (void)protocol::Encode(m, kNode, f);
    return f;
  }
  CanFrame EncodedFaultInject() {
    protocol::FaultInjectMsg m{};
    m.mode = static_cast<protocol::FaultMode>(in_.U8() % 3);
    m.delta = static_cast<double>(in_.U16()) / 1e4;
    m.counter = in_.U8();
    CanFrame f{};
    (void)protocol::Encode(m, kNode, f);
    return f;
  }

  void ToFirmware(const CanFrame& f, bool honest) {
    Inspect(f, honest);
    protocol::RunControlMsg rc{};
    if (protocol::Decode(f, rc) == DecodeStatus::kOk && rc.command == protocol::RunCommand::kStop &&
        protocol::NodeIdOf(f.id) == kNode) {
      stop_nonces_sent_.set(rc.run_nonce);
    }
    if (protocol::MessageIdOf(f.id) == static_cast<uint8_t>(MessageId::kState)) e2e_.Check(f);
    (void)bus_.b().Send(f);  // the task reads it at its next service
  }
  void ToPlant(const CanFrame& f, bool honest) {
    Inspect(f, honest);
    (void)plant_.Offer(f);
    CheckPlant();
  }
  void Inspect(const CanFrame& f, bool honest) {
    CheckDecoders(f);
    if (honest) {
      last_honest_ = f;
      have_honest_ = true;
    }
  }

  // Every single-bit flip inside the DLC of a good frame fails every decoder
  // (CRC-8 SAE J1850 detects every single-bit error); the flipped frame then
  // goes where the fuzzer says.
  void FlipLastHonest() {
    const uint8_t bit = in_.U8();
    const bool to_plant = in_.Bit();
    if (!have_honest_ || last_honest_.dlc == 0 || last_honest_.dlc > 8) return;
    if (CheckDecoders(last_honest_) != 1) return;  // the encoder refused its values
    CanFrame bad = last_honest_;
    const unsigned b = bit % (8U * bad.dlc);
    bad.data[b / 8] = static_cast<uint8_t>(bad.data[b / 8] ^ (1U << (b % 8)));
    HIL_FUZZ_CHECK(CheckDecoders(bad) == 0);
    if (to_plant) {
      ToPlant(bad, false);
    } else {
      ToFirmware(bad, false);
    }
  }

  // The plant's start (the fuzzer picks lockstep or real time and the nonce).
  void StartHonestly() {
    const bool realtime = in_.Bit();
    StartHonestly(realtime, in_.U16());
  }
  void StartHonestly(bool realtime, uint16_t nonce) {
    protocol::RunControlMsg m{};
    m.command = realtime ? protocol::RunCommand::kStartRealTime : protocol::RunCommand::kStartLockstep;
    m.period_ns = 1000000U;
    m.counter = control_counter_;
    control_counter_ = protocol::NextCounter(control_counter_);
    m.run_nonce = nonce;
    CanFrame f{};
    HIL_FUZZ_CHECK(protocol::Encode(m, kNode, f) == protocol::EncodeStatus::kOk);
    ToFirmware(f, true);
  }

  // One service of the task as its platform drives it: before the start only
  // polls and announcements; then the started mode's call (real time: a
  // timer tick, or an event-triggered ServeState, as the fuzzer says).
  void Service() {
    const uint8_t how = in_.U8();
    Service(how, (how & 1U) ? 0 : in_.U16());
  }
  void Service(uint8_t how, uint16_t sample_step) {
    task_.Poll();
    if (!task_.started()) {
      task_.AnnounceWaiting();
    } else if (task_.start_command() == protocol::RunCommand::kStartLockstep) {
      (void)task_.ServiceLockstep();
    } else if (how & 1U) {
      task_.TickRealTime((how & 2U) != 0);
    } else {
      task_.ServeState(sample_step);
    }
  }

  // The honest loop, as hil-sim runs it, with whatever else was injected
  // still queued on the bus.
  void LockstepPeriods(int n) {
    for (int i = 0; i < n; ++i) {
      const plant::StateOut out = plant_.StateFrames();
      CheckDecoders(out.frame);
      for (int c = 0; c < out.copies; ++c) {
        if (protocol::MessageIdOf(out.frame.id) == static_cast<uint8_t>(MessageId::kState)) {
          e2e_.Check(out.frame);
        }
        (void)bus_.b().Send(out.frame);
      }
      if (!task_.started()) StartHonestly(false, 0x5EED);
      Service(1, 0);  // real time: a tick on time
      DrainFirmwareOutput();
      CheckTask();
      if (!plant_.ready()) return;  // unanswered: the bus driver would re-send or time out
      const plant::PeriodRecord rec = plant_.Advance();
      HIL_FUZZ_CHECK(std::isfinite(rec.u_Nm) && std::isfinite(rec.tau_Nm));
      CheckPlant();
    }
  }

  // Every frame the task sent: a valid Command or FirmwareStatus of its
  // node; offered to the plant as the bus would deliver it.
  void DrainFirmwareOutput() {
    CanFrame f{};
    while (bus_.b().Receive(f)) {
      HIL_FUZZ_CHECK(protocol::NodeIdOf(f.id) == kNode);
      HIL_FUZZ_CHECK(CheckDecoders(f) == 1);
      if (protocol::MessageIdOf(f.id) == static_cast<uint8_t>(MessageId::kCommand)) {
        protocol::CommandMsg c{};
        HIL_FUZZ_CHECK(protocol::Decode(f, c) == DecodeStatus::kOk);
        HIL_FUZZ_CHECK(std::isfinite(c.u_Nm));
        if (c.flags & protocol::kFwFlagSafeState) HIL_FUZZ_CHECK(c.u_Nm == 0.0);
        last_honest_ = f;
        have_honest_ = true;
      } else {
        HIL_FUZZ_CHECK(protocol::MessageIdOf(f.id) ==
                       static_cast<uint8_t>(MessageId::kFirmwareStatus));
      }
      (void)plant_.Offer(f);
      CheckPlant();
    }
  }

  void CheckTask() const {
    const app::TaskCounters& c = task_.counters();
    HIL_FUZZ_CHECK(c.steps <= c.states_received);
    HIL_FUZZ_CHECK(!task_.stop_requested() || task_.started());
    // Only a valid stop with the nonce of the start the task took ends the
    // run (a forged stop, any other nonce, never does).
    HIL_FUZZ_CHECK(!task_.stop_requested() || stop_nonces_sent_.test(task_.run_nonce()));
    HIL_FUZZ_CHECK(std::isfinite(task_.last_command_Nm()));
    if (task_.safe()) HIL_FUZZ_CHECK(task_.last_command_Nm() == 0.0);
  }

  void CheckPlant() const {
    const double u = plant_.command_Nm();
    HIL_FUZZ_CHECK(std::isfinite(u));
    HIL_FUZZ_CHECK(std::fabs(u) <= limit_Nm_);
    HIL_FUZZ_CHECK(plant_.port_counters().commands_accepted <=
                   plant_.port_counters().command_e2e.Of(E2eResult::kOk) +
                       plant_.port_counters().command_e2e.Of(E2eResult::kOkSomeLost));
  }

  FuzzInput& in_;
  bus::MemoryBus<16> bus_;  // a(): the firmware's end, b(): the plant's
  app::ControlTask<S> task_;
  plant::LockstepPlant plant_;
  E2eModel e2e_;
  double limit_Nm_;
  CanFrame last_honest_{};
  bool have_honest_ = false;
  uint8_t control_counter_ = 0;  // the plant's RunControl counter
  std::bitset<65536> stop_nonces_sent_;  // nonces of the valid stops sent to the task
};

}  // namespace
}  // namespace hil::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace hil::fuzz;
  static const bool loaded = (LoadScenarios(), true);
  (void)loaded;
  FuzzInput in(data, size);
  const uint8_t pick = in.U8();
  const hil::config::Scenario& s = g_scenarios[pick % kScenarioCount].scenario;
  switch ((pick / kScenarioCount) % 3) {
    case 0: Loop<double>(s, in).Run(); break;
    case 1: Loop<float>(s, in).Run(); break;
    default: Loop<hil::fixed::ControlFixed>(s, in).Run(); break;
  }
  return 0;
}
