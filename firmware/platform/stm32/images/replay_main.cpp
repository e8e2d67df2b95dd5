// The replay image: the firmware's control task (firmware/app/control_task.hpp,
// the code hil-mcu-firmware runs on CAN1) on a recorded bus log, for
// hil-replay --sil. The host writes the record's lockstep wake-ups
// (firmware/platform/linux/replay/replay.hpp) as a text file, one line each:
//   ID#DATA   a frame the firmware received (State or RunControl of its node)
//   .         a wake-up of the firmware: Poll, then ServiceLockstep
// The image reads it over semihosting (in=PATH on its command line), queues
// the frames on a replay bus and, at each ".", prints one line: "replay
// ID#DATA STEP" of the Command the task sent (STEP: the period it stepped
// on), or "replay - STEP". After the record's stop (or conflicting States,
// which end the firmware's run) every "." is answered "replay -". The
// scenario's controller side and the scalar are
// compiled in as in the PIL image (HIL_PIL_SCENARIO). Exit status 0 at the
// file's end, 2 when it cannot be read, 3 on a line that is not a frame or
// ".", 4 when a batch holds more frames than the bus queues.
#include <cstdint>

#include "firmware/app/control_task.hpp"
#include "firmware/platform/stm32/command_line.hpp"
#include "firmware/platform/stm32/console.hpp"
#include "firmware/platform/stm32/images/image_scalar.hpp"
#include "firmware/platform/stm32/semihosting.hpp"
#include "sil_scenario.hpp"  // generated: hil::sil_scenario

namespace {

namespace semihosting = hil::stm32f4::semihosting;
using hil::protocol::CanFrame;
using hil::stm32f4::ConsoleLine;
using hil::stm32f4::PrintLine;

constexpr int kExitUnreadable = 2;
constexpr int kExitBadLine = 3;
constexpr int kExitBatchTooLong = 4;
constexpr std::size_t kQueue = 256;  // frames of one batch

// Serves the queued frames in order; keeps the last Command sent.
class ReplayBus final : public hil::bus::CanBus {
 public:
  bool Push(const CanFrame& f) {
    if (count_ == kQueue) return false;
    frames_[count_++] = f;
    return true;
  }
  void ClearSent() { sent_command_ = false; }
  [[nodiscard]] bool sent_command() const { return sent_command_; }
  [[nodiscard]] const CanFrame& command() const { return command_; }

 private:
  bool DoReceive(CanFrame& f) override {
    if (next_ == count_) {
      next_ = count_ = 0;
      return false;
    }
    f = frames_[next_++];
    return true;
  }
  bool DoSend(const CanFrame& f) override {
    if (hil::protocol::MessageIdOf(f.id) ==
            static_cast<std::uint8_t>(hil::protocol::MessageId::kCommand) &&
        !sent_command_) {
      command_ = f;
      sent_command_ = true;
    }
    return true;
  }
  bool DoWaitReadable(std::int64_t /*timeout_ns*/) override { return next_ < count_; }
  hil::bus::BusStats DoStats() const override { return {}; }

  CanFrame frames_[kQueue] = {};
  std::size_t count_ = 0, next_ = 0;
  CanFrame command_{};
  bool sent_command_ = false;
};

// Lines of a host file over semihosting, through a fixed buffer.
class LineReader {
 public:
  explicit LineReader(std::int32_t handle) : handle_(handle) {}
  // The next line without its newline (NUL-terminated); false at the end.
  bool Next(char* line, std::size_t size) {
    std::size_t n = 0;
    for (;;) {
      if (pos_ == len_) {
        const std::int32_t got = semihosting::Read(handle_, buffer_, sizeof buffer_);
        if (got <= 0) break;
        len_ = static_cast<std::size_t>(got);
        pos_ = 0;
      }
      const char c = buffer_[pos_++];
      if (c == '\n') {
        line[n] = '\0';
        return true;
      }
      if (n + 1 < size) line[n++] = c;
    }
    line[n] = '\0';
    return n > 0;
  }

 private:
  std::int32_t handle_;
  char buffer_[512] = {};
  std::size_t pos_ = 0, len_ = 0;
};

int Hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// "ID#DATA" (3 hex digits, up to 8 bytes) into `f`.
bool ParseFrame(const char* text, CanFrame& f) {
  f = CanFrame{};
  for (int i = 0; i < 3; ++i) {
    const int d = Hex(text[i]);
    if (d < 0) return false;
    f.id = f.id * 16 + static_cast<std::uint32_t>(d);
  }
  if (text[3] != '#') return false;
  const char* p = text + 4;
  while (p[0] != '\0') {
    const int hi = Hex(p[0]);
    const int lo = hi < 0 ? -1 : Hex(p[1]);
    if (lo < 0 || f.dlc == hil::protocol::kMaxDlc) return false;
    f.data[f.dlc++] = static_cast<std::uint8_t>(hi * 16 + lo);
    p += 2;
  }
  return true;
}

void PrintAnswer(const ReplayBus& bus, std::uint32_t step) {
  ConsoleLine line;
  line.Append("replay ");
  if (!bus.sent_command()) {
    line.Append('-');
  } else {
    const CanFrame& f = bus.command();
    static constexpr char kDigits[] = "0123456789ABCDEF";
    for (int shift = 8; shift >= 0; shift -= 4) line.Append(kDigits[(f.id >> shift) & 0xFU]);
    line.Append('#');
    for (std::uint8_t i = 0; i < f.dlc; ++i) {
      line.Append(kDigits[f.data[i] >> 4]).Append(kDigits[f.data[i] & 0xFU]);
    }
  }
  line.Append(' ').AppendUnsigned(step);
  PrintLine(line);
}

using Task = hil::app::ControlTask<hil::stm32f4::ImageScalar>;

// One "." of the file: a wake of the lockstep loop (pil_main's, run_task.hpp).
void Answer(Task& task, ReplayBus& bus, bool& ended) {
  bus.ClearSent();
  if (!ended) {
    task.Poll();
    if (task.e2e_fault()) {
      ended = true;
    } else if (task.started()) {
      (void)task.ServiceLockstep();
    }
    if (task.stop_requested()) ended = true;
  }
  PrintAnswer(bus, task.step());
}

}  // namespace

int main() {
  char command_line[160];
  const char* in = nullptr;
  if (semihosting::CommandLine(command_line, sizeof command_line)) {
    in = hil::stm32f4::FindArgument(command_line, "in");
  }
  char path[128] = {};
  for (std::size_t i = 0; in != nullptr && in[i] != '\0' && in[i] != ' ' && i + 1 < sizeof path;
       ++i) {
    path[i] = in[i];
  }
  ConsoleLine banner;
  banner.Append("[hil-replay] scenario ").Append(hil::sil_scenario::kName);
  banner.Append(" scalar ").Append(hil::stm32f4::kImageScalarName);
  PrintLine(banner);
  const std::int32_t handle = path[0] != '\0' ? semihosting::OpenForReading(path) : -1;
  if (handle < 0) {
    PrintLine("[hil-replay] cannot read the batch file (in=PATH)");
    return kExitUnreadable;
  }
  hil::app::ControlTaskConfig config;
  config.law = hil::sil_scenario::MakeLawConfig(1.0 / hil::sil_scenario::kControlRateHz);
  config.node_id = static_cast<std::uint8_t>(hil::sil_scenario::kNodeId);
  config.expected_start = hil::protocol::RunCommand::kStartLockstep;
  config.expected_period_ns =
      static_cast<std::uint32_t>(1e9 / hil::sil_scenario::kControlRateHz + 0.5);
  static ReplayBus bus;
  static Task task(config, bus);
  LineReader reader(handle);
  char line[40];
  bool ended = false;
  int status = 0;
  while (status == 0 && reader.Next(line, sizeof line)) {
    CanFrame f{};
    if (line[0] == '.' && line[1] == '\0') {
      Answer(task, bus, ended);
    } else if (!ParseFrame(line, f)) {
      status = kExitBadLine;
    } else if (!bus.Push(f)) {
      status = kExitBatchTooLong;
    }
  }
  semihosting::Close(handle);
  ConsoleLine end;
  end.Append("[hil-replay] end: steps ").AppendUnsigned(task.counters().steps);
  end.Append(", commands ").AppendUnsigned(task.counters().commands_sent);
  PrintLine(end);
  return status;
}
