#include "tests/replay/lockstep_record.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>

#include "common/bus/memory_bus.hpp"
#include "common/config/law_config.hpp"
#include "firmware/app/control_task.hpp"
#include "hil_plant/emulator/lockstep_plant.hpp"
#include "hil_plant/run/run_plan.hpp"

namespace hil::replay_test {
namespace {

using protocol::CanFrame;

class Log {
 public:
  void Frame(const CanFrame& f, int64_t t_ns) {
    char head[48];
    std::snprintf(head, sizeof head, "(%" PRId64 ".%06" PRId64 ") vcan0 %03X#",
                  t_ns / 1'000'000'000, (t_ns % 1'000'000'000) / 1000, static_cast<unsigned>(f.id));
    text_ += head;
    for (uint8_t i = 0; i < f.dlc; ++i) {
      char byte[4];
      std::snprintf(byte, sizeof byte, "%02X", f.data[i]);
      text_ += byte;
    }
    text_ += '\n';
  }
  void Line(const std::string& line) { text_ += line + "\n"; }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

// Frames the firmware of `node` never receives or must reject.
void Noise(Log& log, uint64_t k, int64_t t_ns, uint8_t node) {
  CanFrame f{};
  (void)protocol::Encode(
      protocol::PlantStatusMsg{protocol::PlantMode::kLockstep, static_cast<uint32_t>(k), 0,
                               protocol::kProtocolVersion, protocol::CounterOf(k)},
      0, f);
  log.Frame(f, t_ns);
  (void)protocol::Encode(
      protocol::FaultInjectMsg{protocol::FaultMode::kFollowSchedule, 1.0, protocol::CounterOf(k)},
      0, f);
  log.Frame(f, t_ns);
  (void)protocol::Encode(protocol::StateMsg{0.25, -0.5, protocol::CounterOf(k)},
                         static_cast<uint8_t>(node ^ 3U), f);
  log.Frame(f, t_ns);  // another node's State
  (void)protocol::Encode(protocol::StateMsg{9.0, 9.0, protocol::CounterOf(k + 1)}, node, f);
  f.data[0] ^= 0x40;
  log.Frame(f, t_ns);  // this node's State id, bad CRC: rejected
  log.Line("(1700000000.000000) vcan0 1ABCDE00#0102");
  log.Line("(1700000000.000000) vcan0 010#R");
}

template <typename S>
std::string Record(const config::Scenario& s, const RecordOptions& o) {
  const double rate_hz = s.controller.run.control_rate_hz;
  const double period_s = 1.0 / rate_hz;
  const auto period_ns = static_cast<int64_t>(std::llround(period_s * 1e9));
  const auto node = static_cast<uint8_t>(s.controller.run.node_id);
  bus::MemoryBus<8> bus;
  app::ControlTaskConfig tc;
  tc.law = config::LawConfigFor(s.controller, period_s);
  tc.node_id = node;
  tc.max_counter_gap = static_cast<uint8_t>(s.controller.e2e.max_counter_gap);
  app::ControlTask<S> task(tc, bus.a());
  plant::LockstepPlant plant(plant::PlantConfigFor(s, period_s), node,
                             s.controller.run.command_latency_s);
  Log log;
  const int64_t t0_ns = 1'700'000'000'000'000'000;
  CanFrame f{};
  protocol::RunControlMsg rc{protocol::RunCommand::kStartLockstep, static_cast<uint32_t>(period_ns),
                             0, o.nonce};
  (void)protocol::Encode(rc, node, f);
  log.Frame(f, t0_ns);
  (void)bus.b().Send(f);
  const auto n = static_cast<uint64_t>(std::llround(o.duration_s * rate_hz));
  for (uint64_t k = 0; k < n; ++k) {
    const int64_t t_ns = t0_ns + 1000 + static_cast<int64_t>(k) * period_ns;
    if (o.noise && k % 100 == 50) Noise(log, k, t_ns, node);
    const plant::StateOut out = plant.StateFrames();
    for (int c = 0; c < out.copies; ++c) {
      log.Frame(out.frame, t_ns);
      (void)bus.b().Send(out.frame);
    }
    if (out.has_late) {
      log.Frame(out.late, t_ns);
      (void)bus.b().Send(out.late);
    }
    task.Poll();
    (void)task.ServiceLockstep();
    while (bus.b().Receive(f)) {
      log.Frame(f, t_ns + 100'000);
      (void)plant.Offer(f);
    }
    if (!plant.ready()) return "";
    (void)plant.Advance();
  }
  rc.command = protocol::RunCommand::kStop;
  rc.counter = 1;
  (void)protocol::Encode(rc, node, f);
  log.Frame(f, t0_ns + static_cast<int64_t>(n) * period_ns);
  return log.text();
}

}  // namespace

std::string RecordLockstep(const config::Scenario& s, const RecordOptions& o) {
  return host::WithScalar(o.scalar, [&](auto tag) {
    using S = typename decltype(tag)::type;
    return Record<S>(s, o);
  });
}

}  // namespace hil::replay_test
