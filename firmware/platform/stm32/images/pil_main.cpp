// The processor-in-the-loop image: the firmware's control task
// (firmware/app/control_task.hpp, the code hil-firmware and hil-mcu-firmware
// run) on a serial CAN link instead of bxCAN — bus::SlcanBus (Lawicel ASCII
// lines, common/bus/slcan_bus.hpp) on USART1 at 115200 bit/s, in the
// application role: the image opens the channel of whatever adapter is on
// the line (can-utils' slcanpty inside User-Mode Linux under tools/run-pil,
// or a USB-CAN adapter's host side on a real board). No plant inside: the
// plant is hil-plant on the CAN side, unchanged.
//
// The scenario's controller side is compiled in (hil-scenario-header, as in
// hil-mcu-firmware); the scalar is image_scalar.hpp's (Q16 with a Q32
// integrator, or float). Lockstep answers each State as soon as it is read;
// real time steps once per SysTick at the period RunControl announces.
//
// Semihosting arguments (tools/run-pil passes them):
//  - `role=adapter`: the image is the SLCAN adapter (it answers the open
//    commands of the kernel's slcan driver, slcand); default `application`
//    (it opens the channel of an adapter, can-utils' slcanpty).
//  - `rx_wait=spin`: lockstep polls the USART between frames; default
//    `wfi`: sleeps until a byte arrives (usart_wait.hpp).
// Exit status: 0 after RunControl stop, 4 on an unusable period, 3 when
// `peer_wait=S` (semihosting argument; default: wait forever) passed without
// an adapter acknowledging the channel (tools/size-report's stack probe runs
// the image alone). At the end it flushes the line and prints its counters
// (frames, rejected frames, malformed SLCAN lines, UART errors).
#include <cstdint>

#include "common/bus/slcan_bus.hpp"
#include "firmware/app/control_task.hpp"
#include "firmware/platform/stm32/board.hpp"
#include "firmware/platform/stm32/command_line.hpp"
#include "firmware/platform/stm32/console.hpp"
#include "firmware/platform/stm32/images/run_task.hpp"
#include "firmware/platform/stm32/images/image_scalar.hpp"
#include "firmware/platform/stm32/instruction_counter.hpp"
#include "firmware/platform/stm32/semihosting.hpp"
#include "firmware/platform/stm32/systick.hpp"
#include "firmware/platform/stm32/usart.hpp"
#include "firmware/platform/stm32/usart_wait.hpp"
#include "sil_scenario.hpp"  // generated: hil::sil_scenario

using Scalar = hil::stm32f4::ImageScalar;
constexpr const char* kScalarName = hil::stm32f4::kImageScalarName;

namespace {

using hil::stm32f4::ConsoleLine;
using hil::stm32f4::PrintLine;

constexpr auto kNodeId = static_cast<std::uint8_t>(hil::sil_scenario::kNodeId);  // the scenario's
constexpr int kExitBadPeriod = 4;
constexpr int kExitNoPeer = 3;
constexpr std::uint64_t kAnnounceEveryNs = 100'000'000;  // FirmwareStatus while waiting [ns]

// TIM2 widened to 64 bits: nanoseconds under QEMU (its timer model runs at
// 1 GHz of virtual time), 84 MHz ticks on silicon — only differences are used,
// for the open retries and the announce period, so a scale error is harmless.
class WideClock {
 public:
  std::uint64_t NowNs() {
    const std::uint32_t now = hil::stm32f4::InstructionCounter::Now();
    high_ += now < last_ ? (1ULL << 32) : 0;
    last_ = now;
    return high_ | now;
  }

 private:
  std::uint64_t high_ = 0;
  std::uint32_t last_ = 0;
};

template <typename T>
void PrintCount(const char* name, T value) {
  ConsoleLine line;
  line.Append("figure ").Append(name).Append(' ').AppendUnsigned(static_cast<unsigned>(value));
  PrintLine(line);
}

}  // namespace

// True when `key=` of the command line has exactly `value`.
bool ArgumentIs(const char* command_line, const char* key, const char* value) {
  const char* p = hil::stm32f4::FindArgument(command_line, key);
  if (p == nullptr) return false;
  while (*value != '\0' && *p == *value) ++p, ++value;
  return *value == '\0' && (*p == '\0' || *p == ' ');
}

struct ImageArguments {
  std::uint64_t peer_wait_ns = 0;  ///< peer_wait=S [ns]; 0 = wait forever
  bool adapter_role = false;       ///< role=adapter
  bool spin_wait = false;          ///< rx_wait=spin
};

ImageArguments ReadArguments() {
  char command_line[128];
  ImageArguments args;
  if (!hil::stm32f4::semihosting::CommandLine(command_line, sizeof(command_line))) return args;
  double wait_s = 0.0;
  (void)hil::stm32f4::ParseDecimal(hil::stm32f4::FindArgument(command_line, "peer_wait"), wait_s);
  args.peer_wait_ns = wait_s > 0.0 ? static_cast<std::uint64_t>(wait_s * 1e9) : 0;
  args.adapter_role = ArgumentIs(command_line, "role", "adapter");
  args.spin_wait = ArgumentIs(command_line, "rx_wait", "spin");
  return args;
}

namespace {

using PilBus = hil::bus::SlcanBus<16, 512>;
using PilTask = hil::app::ControlTask<Scalar>;

void PrintBanner(const ImageArguments& args) {
  ConsoleLine line;
  line.Append("[hil-pil] ")
      .Append(hil::sil_scenario::kName)
      .Append(", ")
      .Append(kScalarName)
      .Append(", SLCAN on USART1, ")
      .Append(args.adapter_role ? "adapter" : "application")
      .Append(" role, lockstep wait ")
      .Append(args.spin_wait ? "spin" : "wfi");
  PrintLine(line);
}

// Opens the channel (S8, O, repeated until acked), then announces the task
// until RunControl(start). False when peer_wait passed with no adapter.
bool WaitForStart(PilTask& task, PilBus& bus, WideClock& clock, std::uint64_t peer_wait_ns) {
  std::uint64_t next_announce_ns = 0;
  while (!task.started()) {
    const std::uint64_t now = clock.NowNs();
    if (peer_wait_ns != 0 && !bus.IsOpen() && now > peer_wait_ns) {
      PrintLine("[hil-pil] no SLCAN adapter acknowledged the channel (peer_wait passed)");
      return false;
    }
    bus.Service(now);
    if (bus.IsOpen() && now >= next_announce_ns) {
      task.AnnounceWaiting();
      next_announce_ns = now + kAnnounceEveryNs;
    }
    task.Poll();
  }
  return true;
}

void PrintCounters(const PilTask& task, const PilBus& bus, const hil::stm32f4::Usart& uart,
                   std::uint32_t waits) {
  const auto& c = task.counters();
  const auto& s = bus.slcan_stats();
  const auto b = bus.Stats();
  PrintCount("steps", c.steps);
  PrintCount("states_received", c.states_received);
  PrintCount("commands_sent", c.commands_sent);
  PrintCount("states_repeated", c.states_repeated);
  PrintCount("rejected_frames", task.rejected_frames());
  PrintCount("state_bad_crc", c.state_e2e.Of(hil::protocol::E2eResult::kBadCrc));
  PrintCount("slcan_frames_rx", s.frames_rx);
  PrintCount("slcan_malformed_lines", s.malformed_lines);
  PrintCount("slcan_nacks_rx", s.nacks_rx);
  PrintCount("slcan_open_attempts", s.open_attempts);
  PrintCount("bus_tx_dropped", b.tx_dropped_enobufs);
  PrintCount("bus_rx_overruns", b.rx_overruns);
  PrintCount("uart_overruns", uart.counters().overruns);
  PrintCount("uart_dropped_bytes", uart.counters().dropped_bytes);
  PrintCount("uart_rx_bytes", uart.counters().rx_bytes);
  PrintCount("rx_waits", waits);
}

}  // namespace

int main() {
  hil::stm32f4::InstructionCounter::Start();
  WideClock clock;
  const ImageArguments args = ReadArguments();
  hil::stm32f4::EnableUsart1();
  static hil::stm32f4::Usart uart(
      *reinterpret_cast<hil::stm32f4::usart::UsartRegisters*>(hil::stm32f4::usart::kUsart1Base));
  hil::stm32f4::UsartConfig uart_config;
  uart_config.clock_hz = hil::stm32f4::kApb2ClockHz;
  (void)uart.Init(uart_config);  // 115200 from 84 MHz: reachable (static_assert in usart.hpp)
  static hil::stm32f4::UsartSerialPort port(uart);
  hil::bus::SlcanConfig slcan_config;
  slcan_config.role =
      args.adapter_role ? hil::bus::SlcanRole::kAdapter : hil::bus::SlcanRole::kApplication;
  static PilBus bus(port, slcan_config);

  hil::app::ControlTaskConfig config;
  config.law = hil::sil_scenario::MakeLawConfig(1.0 / hil::sil_scenario::kControlRateHz);
  config.node_id = kNodeId;
  static PilTask task(config, bus);
  PrintBanner(args);
  if (!WaitForStart(task, bus, clock, args.peer_wait_ns)) return kExitNoPeer;

  // Lockstep: between frames, sleep until the next byte (nothing queued to
  // send, no frame parsed and waiting); real time sleeps on SysTick instead.
  const bool sleep_between_frames =
      !args.spin_wait && task.start_command() == hil::protocol::RunCommand::kStartLockstep;
  if (sleep_between_frames) uart.EnableReceiveInterrupt();
  std::uint32_t waits = 0;
  if (hil::stm32f4::RunStartedTask(task, "[hil-pil] unusable control period", [&] {
        bus.Service(clock.NowNs());
        if (sleep_between_frames && bus.TxIdle() && !bus.WaitReadable(0)) {
          hil::stm32f4::WaitForUsart1Receive(uart);
          ++waits;
        }
      }) != hil::stm32f4::RunTaskResult::kStopped) {
    return kExitBadPeriod;
  }
  for (int i = 0; i < 1000; ++i) bus.Service(clock.NowNs());  // the last Command out
  PrintCounters(task, bus, uart, waits);
  return 0;
}
