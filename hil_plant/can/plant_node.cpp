#include "hil_plant/can/plant_node.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <vector>

#include "common/protocol/messages.hpp"
#include "common/host/linux_clock.hpp"
#include "hil_plant/core/plant_emulator.hpp"

namespace hil::plant {

const char* ToString(PlantRunStatus s) {
  switch (s) {
    case PlantRunStatus::kOk: return "ok";
    case PlantRunStatus::kStartTimeout: return "firmware never answered (start timeout)";
    case PlantRunStatus::kPeerTimeout: return "firmware went silent (peer timeout)";
    case PlantRunStatus::kInterrupted: return "interrupted";
    case PlantRunStatus::kVersionMismatch:
      return "the firmware speaks another protocol version (see FirmwareStatus)";
  }
  return "?";
}

namespace {

using host::MonotonicNs;

// Reads the plant's frames: Commands for our node, FaultInject frames.
class PlantBusSide {
 public:
  PlantBusSide(bus::CanBus& bus, uint8_t node, PlantNodeStats& stats, PlantEmulator& plant)
      : bus_(bus), node_(node), stats_(stats), plant_(plant) {}

  struct Command {
    bool valid = false;
    protocol::CommandMsg msg{};
    int64_t rx_mono_ns = 0;
  };

  // Drains the queue. Calls on_command(cmd) for each new valid Command.
  template <typename OnCommand>
  void Drain(int64_t realtime_offset_ns, OnCommand&& on_command) {
    protocol::CanFrame f{};
    while (bus_.Receive(f)) {
      const uint8_t msg = protocol::MessageIdOf(f.id);
      if (!protocol::FindMessage(f.id)) {
        ++stats_.unknown_ids;
        continue;
      }
      if (protocol::NodeIdOf(f.id) != node_) {
        ++stats_.frames_other;
        continue;
      }
      if (msg == static_cast<uint8_t>(protocol::MessageId::kCommand)) {
        protocol::CommandMsg c{};
        const protocol::DecodeStatus st = protocol::Decode(f, c);
        const protocol::E2eResult r = command_checker_.Check(st, c.counter);
        stats_.command_e2e = command_checker_.counters();
        if (!protocol::IsNewData(r)) continue;
        Command cmd;
        cmd.valid = true;
        cmd.msg = c;
        cmd.rx_mono_ns = f.rx_timestamp_ns
                             ? static_cast<int64_t>(f.rx_timestamp_ns) - realtime_offset_ns
                             : MonotonicNs();
        on_command(cmd);
      } else if (msg == static_cast<uint8_t>(protocol::MessageId::kFaultInject)) {
        protocol::FaultInjectMsg fi{};
        const protocol::DecodeStatus st = protocol::Decode(f, fi);
        const protocol::E2eResult r = fault_checker_.Check(st, fi.counter);
        stats_.fault_e2e = fault_checker_.counters();
        if (!protocol::IsNewData(r)) continue;
        if (fi.mode == protocol::FaultMode::kOverrideDelta) {
          plant_.SetDeltaOverride(fi.delta);
        } else {
          plant_.ClearDeltaOverride();
        }
        ++stats_.fault_frames_applied;
      } else if (msg == static_cast<uint8_t>(protocol::MessageId::kFirmwareStatus)) {
        protocol::FirmwareStatusMsg fs{};
        if (protocol::Decode(f, fs) == protocol::DecodeStatus::kOk) {
          firmware_seen_ = true;
          stats_.firmware_protocol_version = fs.protocol_version;
        }
      } else {
        ++stats_.frames_other;
      }
    }
  }

  [[nodiscard]] bool firmware_seen() const { return firmware_seen_; }

  bool Send(const protocol::CanFrame& f) {
    if (bus_.Send(f)) return true;
    ++stats_.send_failures;
    return false;
  }

 private:
  bus::CanBus& bus_;
  uint8_t node_;
  PlantNodeStats& stats_;
  PlantEmulator& plant_;
  bool firmware_seen_ = false;
  protocol::E2eChecker command_checker_{protocol::E2eChecker::Config{15}};
  protocol::E2eChecker fault_checker_{protocol::E2eChecker::Config{15}};
};

// Waits until the firmware announces itself (FirmwareStatus), so that the
// start frame is not sent into the void.
PlantRunStatus WaitForFirmware(PlantBusSide& side, bus::CanBus& bus, const PlantNodeOptions& o,
                               const PlantNodeStats& stats, volatile const int* stop) {
  const int64_t began = MonotonicNs();
  while (!side.firmware_seen()) {
    if (stop && *stop) return PlantRunStatus::kInterrupted;
    if (MonotonicNs() - began > static_cast<int64_t>(o.start_timeout_s * 1e9)) {
      return PlantRunStatus::kStartTimeout;
    }
    if (bus.WaitReadable(100000000)) side.Drain(0, [](const PlantBusSide::Command&) {});
  }
  if (stats.firmware_protocol_version != protocol::kProtocolVersion) {
    if (!o.quiet) {
      std::fprintf(stderr, "hil-plant: the firmware speaks protocol version %u, this plant %u\n",
                   stats.firmware_protocol_version, protocol::kProtocolVersion);
    }
    return PlantRunStatus::kVersionMismatch;
  }
  return PlantRunStatus::kOk;
}

// Lockstep: counter = step mod 16 (the plant never skips a period there, and a
// re-send repeats the counter). Real time: pass the frame count, +1 per State
// sent, so that periods the plant integrated without publishing (it woke
// late) do not look like lost frames to the firmware's E2E check.
protocol::CanFrame StateFrame(const PlantEmulator& plant, uint8_t node, int counter = -1) {
  protocol::CanFrame f{};
  const uint8_t c = static_cast<uint8_t>((counter < 0 ? plant.step() : counter) & 0x0F);
  const protocol::StateMsg s{plant.state().position_rad, plant.state().velocity_rad_s, c};
  (void)protocol::Encode(s, node, f);
  return f;
}

void SendRunControl(PlantBusSide& side, protocol::RunCommand cmd, uint32_t period_ns,
                    uint8_t& counter, uint8_t node) {
  protocol::CanFrame f{};
  (void)protocol::Encode(protocol::RunControlMsg{cmd, period_ns, counter}, node, f);
  counter = static_cast<uint8_t>((counter + 1) & 0x0F);
  side.Send(f);
}

void SendPlantStatus(PlantBusSide& side, const PlantEmulator& plant, protocol::PlantMode mode,
                     bool saturated, const PlantNodeStats& stats, uint8_t& counter,
                     uint8_t node) {
  protocol::PlantStatusMsg m{};
  m.mode = mode;
  m.step = static_cast<uint32_t>(plant.step());
  m.flags = static_cast<uint8_t>(
      (saturated ? protocol::kPlantFlagActuatorSaturated : 0) |
      (plant.delta_override_active() ? protocol::kPlantFlagDeltaOverride : 0) |
      ((stats.command_e2e.Rejected() + stats.fault_e2e.Rejected() + stats.unknown_ids) > 0
           ? protocol::kPlantFlagE2eErrors
           : 0));
  m.counter = counter;
  counter = static_cast<uint8_t>((counter + 1) & 0x0F);
  protocol::CanFrame f{};
  (void)protocol::Encode(m, node, f);
  side.Send(f);
}

void Record(const config::Scenario& s, const PeriodRecord& rec, uint64_t stride, double latency_s,
            RunMetrics& metrics, RunLog& log) {
  const control::ReferenceSample<double> ref = s.controller.reference.At(rec.t_s);
  metrics.Add(rec.t_s, rec.start.position_rad - ref.position_rad, rec.u_Nm, rec.tau_Nm, rec.delta,
              rec.saturated);
  if (rec.step % stride == 0) {
    const double nan = std::nan("");
    log.Push(LogRow{rec.t_s, rec.start.position_rad, ref.position_rad, rec.start.velocity_rad_s,
                    ref.velocity_rad_s, rec.u_Nm, rec.tau_Nm, rec.delta, {nan, nan, nan, nan},
                    latency_s});
  }
}

class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), last_(MonotonicNs()) {}
  void Show(uint64_t k, uint64_t n, const char* mode) {
    if (quiet_) return;
    const int64_t now = MonotonicNs();
    if (k < n && now - last_ < 1000000000LL) return;
    last_ = now;
    std::fprintf(stderr, "\rhil-plant: %s %5.1f %% (%" PRIu64 " / %" PRIu64 " periods)%s", mode,
                 100.0 * static_cast<double>(k) / static_cast<double>(n), k, n,
                 k == n ? "\n" : "");
  }

 private:
  bool quiet_;
  int64_t last_;
};

PlantRunStatus RunLockstep(const config::Scenario& s, const PlantNodeOptions& o,
                           bus::CanBus& bus, RunMetrics& metrics, RunLog& log,
                           PlantNodeStats& stats, volatile const int* stop) {
  const double period_s = 1.0 / o.sim.control_rate_hz;
  const uint32_t period_ns = static_cast<uint32_t>(std::llround(period_s * 1e9));
  const uint8_t node = static_cast<uint8_t>(o.node_id);
  PlantEmulator plant(PlantConfigFor(s, period_s));
  PlantBusSide side(bus, node, stats, plant);
  const uint64_t n = PeriodCount(o.sim);
  const uint64_t stride = LogStride(o.sim);
  log.Reserve(static_cast<std::size_t>(n / stride + 1));
  uint8_t rc_counter = 0, status_counter = 0;
  Progress progress(o.quiet);
  const int64_t resend_ns = static_cast<int64_t>(o.resend_interval_s * 1e9);

  if (const PlantRunStatus w = WaitForFirmware(side, bus, o, stats, stop);
      w != PlantRunStatus::kOk) {
    return w;
  }
  SendRunControl(side, protocol::RunCommand::kStartLockstep, period_ns, rc_counter, node);
  for (uint64_t k = 0; k < n; ++k) {
    const uint8_t want = static_cast<uint8_t>(k & 0x0F);
    side.Send(StateFrame(plant, node));
    ++stats.states_sent;
    // No clock reads on the fast path (each is a system call under UML):
    // time is counted in unanswered waits of resend_interval each.
    const double limit_s = k == 0 ? o.start_timeout_s : o.peer_timeout_s;
    const int64_t max_waits = static_cast<int64_t>(limit_s / o.resend_interval_s) + 1;
    int64_t waits = 0;
    bool answered = false;
    double u = 0.0;
    while (!answered) {
      if (stop && *stop) return PlantRunStatus::kInterrupted;
      if (!bus.WaitReadable(resend_ns)) {
        if (++waits > max_waits) {
          return k == 0 ? PlantRunStatus::kStartTimeout : PlantRunStatus::kPeerTimeout;
        }
        // Our State or its Command was lost (or the firmware is slow): send
        // the same State again; the firmware answers a repeat with the same
        // Command. Until the first answer, repeat the start too.
        if (k == 0) {
          SendRunControl(side, protocol::RunCommand::kStartLockstep, period_ns, rc_counter, node);
        }
        side.Send(StateFrame(plant, node));
        ++stats.states_resent;
        continue;
      }
      side.Drain(0, [&](const PlantBusSide::Command& c) {
        if (c.msg.echo_counter != want) {
          ++stats.commands_stale;
          return;
        }
        answered = true;
        u = c.msg.u_Nm;
      });
    }
    ++stats.commands_applied;
    (void)plant.ScheduleCommand(u, plant.time_s() + o.sim.command_latency_s);
    const PeriodRecord rec = plant.AdvancePeriod();
    Record(s, rec, stride, std::nan(""), metrics, log);
    ++stats.periods;
    if (k % 100 == 99) {
      SendPlantStatus(side, plant, protocol::PlantMode::kLockstep, rec.saturated, stats,
                      status_counter, node);
    }
    progress.Show(k + 1, n, "lockstep");
  }
  for (int i = 0; i < 3; ++i) {
    SendRunControl(side, protocol::RunCommand::kStop, period_ns, rc_counter, node);
  }
  return PlantRunStatus::kOk;
}

PlantRunStatus RunRealTime(const config::Scenario& s, const PlantNodeOptions& o,
                           bus::CanBus& bus, RunMetrics& metrics, RunLog& log,
                           PlantNodeStats& stats, volatile const int* stop) {
  const double period_s = 1.0 / o.sim.control_rate_hz;
  const int64_t period_ns = std::llround(period_s * 1e9);
  const uint8_t node = static_cast<uint8_t>(o.node_id);
  PlantEmulator plant(PlantConfigFor(s, period_s));
  PlantBusSide side(bus, node, stats, plant);
  const uint64_t n = PeriodCount(o.sim);
  const uint64_t stride = LogStride(o.sim);
  log.Reserve(static_cast<std::size_t>(n / stride + 1));
  std::vector<double> latencies;
  latencies.reserve(static_cast<std::size_t>(n) + 16);
  uint8_t rc_counter = 0, status_counter = 0;
  Progress progress(o.quiet);
  const int64_t offset = host::RealtimeMinusMonotonicNs();

  int64_t state_sent_ns[16] = {};
  if (const PlantRunStatus w = WaitForFirmware(side, bus, o, stats, stop);
      w != PlantRunStatus::kOk) {
    return w;
  }
  // Real time starts with the start frame: t = 0 is this instant on our
  // clock, and the firmware starts its own on receiving it. The plant holds
  // u = 0 until the first Command arrives.
  SendRunControl(side, protocol::RunCommand::kStartRealTime, static_cast<uint32_t>(period_ns),
                 rc_counter, node);
  const int64_t t0 = MonotonicNs();
  uint32_t state_frames = 0;
  side.Send(StateFrame(plant, node, 0));
  state_sent_ns[0] = t0;
  ++state_frames;
  ++stats.states_sent;
  int64_t last_command_ns = t0;
  double period_latency = std::nan("");
  while (plant.step() < n) {
    if (stop && *stop) return PlantRunStatus::kInterrupted;
    const int64_t tick = t0 + static_cast<int64_t>(plant.step() + 1) * period_ns;
    host::SleepUntilNs(tick);
    const int64_t woke = MonotonicNs();
    if (woke - tick > period_ns) ++stats.plant_overruns;
    // Commands that arrived since the last tick: apply each at its kernel
    // receive time (clamped into the period about to be integrated).
    const double t_prev = plant.time_s();
    side.Drain(offset, [&](const PlantBusSide::Command& c) {
      const double at_s = std::max(t_prev, static_cast<double>(c.rx_mono_ns - t0) * 1e-9);
      (void)plant.ScheduleCommand(c.msg.u_Nm, at_s);
      const double lat =
          static_cast<double>(c.rx_mono_ns - state_sent_ns[c.msg.echo_counter & 0x0F]) * 1e-9;
      if (lat >= 0 && latencies.size() < latencies.capacity()) latencies.push_back(lat);
      period_latency = lat;
      ++stats.commands_applied;
      last_command_ns = c.rx_mono_ns;
    });
    // Integrate every period the wall clock has passed (the plant is physics:
    // it never skips time), then publish the newest state.
    const uint64_t elapsed = static_cast<uint64_t>((MonotonicNs() - t0) / period_ns);
    const uint64_t target = std::min<uint64_t>(n, std::max<uint64_t>(elapsed, plant.step() + 1));
    while (plant.step() < target) {
      const PeriodRecord rec = plant.AdvancePeriod();
      Record(s, rec, stride, period_latency, metrics, log);
      period_latency = std::nan("");
      ++stats.periods;
      if (rec.step % 100 == 99) {
        SendPlantStatus(side, plant, protocol::PlantMode::kRealTime, rec.saturated, stats,
                        status_counter, node);
      }
    }
    if (plant.step() < n) {
      const int c = static_cast<int>(state_frames & 0x0F);
      side.Send(StateFrame(plant, node, c));
      state_sent_ns[c] = MonotonicNs();
      ++state_frames;
      ++stats.states_sent;
    }
    if (MonotonicNs() - last_command_ns > static_cast<int64_t>(o.peer_timeout_s * 1e9)) {
      return PlantRunStatus::kPeerTimeout;
    }
    progress.Show(plant.step(), n, "real time");
  }
  for (int i = 0; i < 3; ++i) {
    SendRunControl(side, protocol::RunCommand::kStop, static_cast<uint32_t>(period_ns),
                   rc_counter, node);
  }
  std::sort(latencies.begin(), latencies.end());
  stats.latency_samples = latencies.size();
  if (!latencies.empty()) {
    auto q = [&](double p) {
      return latencies[static_cast<std::size_t>(p * static_cast<double>(latencies.size() - 1))];
    };
    stats.latency_p50_s = q(0.5);
    stats.latency_p99_s = q(0.99);
    stats.latency_p999_s = q(0.999);
    stats.latency_max_s = latencies.back();
  }
  return PlantRunStatus::kOk;
}

}  // namespace

PlantRunStatus RunPlantNode(const config::Scenario& scenario, const PlantNodeOptions& options,
                            bus::CanBus& bus, RunMetrics& metrics, RunLog& log,
                            PlantNodeStats& stats, volatile const int* stop_flag) {
  log.set_with_latency(!options.lockstep);
  return options.lockstep
             ? RunLockstep(scenario, options, bus, metrics, log, stats, stop_flag)
             : RunRealTime(scenario, options, bus, metrics, log, stats, stop_flag);
}

}  // namespace hil::plant
