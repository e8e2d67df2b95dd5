// hil-replay's engine: a recorded bus log's States fed to the firmware's own
// control task (firmware/app/control_task.hpp, as hil-firmware runs it) through
// a replay bus, and the Commands it sends compared with the recorded ones bit
// for bit (id, length, payload bytes).
//
// Lockstep semantics: the plant owns time; each new State is answered by one
// Command (the Command for period k answers State k), a re-sent State by the
// held Command. The firmware's wake-ups (Poll, then ServiceLockstep, as
// hil-firmware's lockstep loop runs them) are read off the record: the State
// and RunControl frames of the node logged before a run of k recorded
// Commands were received in k wake-ups, each of the last k States ending one
// (WakePoints: frames that queued up while the firmware was slow, e.g. the
// plant's repeated start announcements, are drained together). The Commands
// the task sends and the recorded ones are compared in order. The task steps
// on recorded States only, so a difference does not feed back: the replay
// goes on and counts the identical Commands after it too.
//
// Every frame of the node on a State, Command or RunControl id is validated
// first (length, CRC over the data id, ranges): one that fails is reported
// and not used. Frames of other ids or nodes (FaultInject, heartbeats, a
// flood) are skipped and counted. The run ends at the RunControl stop.
// HOST-ONLY (vectors, strings); the task itself runs as in the firmware.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/fixed/fixed_scalar_math.hpp"
#include "common/protocol/can_frame.hpp"
#include "common/protocol/messages.hpp"
#include "firmware/app/control_task.hpp"
#include "firmware/platform/linux/replay/candump_log.hpp"

namespace hil::replay {

// A frame of the node that failed validation.
struct InvalidFrame {
  std::size_t line = 0;
  std::string message;  // "State", "Command", "RunControl"
  std::string reason;   // the decode status (bad_crc, bad_length, out_of_range)
};

// The first Command that is not bit-identical.
struct CommandDifference {
  uint64_t index = 0;                       // 0-based among the Commands compared
  uint32_t period = 0;                      // the period the replayed task stepped on (State k)
  std::size_t line = 0;                     // the recorded Command's line (0: none recorded)
  int64_t record_ns = 0;                    // its candump time after the start frame [ns]
  bool recorded = false, replayed = false;  // which side has a Command
  protocol::CanFrame recorded_frame{}, replayed_frame{};
};

struct ReplayReport {
  bool started = false;                   // the task took the record's RunControl start
  bool stopped = false;                   // the record's RunControl stop was reached
  bool e2e_fault = false;                 // conflicting States: the firmware ended its run there
  bool start_seen = false;                // a valid RunControl start of the node is logged
  protocol::RunControlMsg first_start{};  // the first of them (taken or not)
  int64_t start_ns = 0;                   // candump time of the start frame [ns]
  protocol::RunControlMsg start{};
  std::size_t start_line = 0;
  uint64_t states = 0;             // valid States of the node fed to the task
  uint64_t commands_recorded = 0;  // valid Commands of the node in the record
  uint64_t commands_replayed = 0;  // Commands compared (recorded or replayed)
  uint64_t identical = 0;
  uint64_t differences = 0;
  uint64_t skipped = 0;     // frames of other ids or nodes
  uint64_t after_stop = 0;  // frames of the node after the stop or an E2E fault (not used)
  uint64_t invalid_count = 0;
  std::vector<InvalidFrame> invalid;  // the first kMaxListed of them
  std::optional<CommandDifference> first_difference;
  // The record misses Commands the firmware sent: a recorded Command whose
  // counter is neither the last one's (a re-send) nor the next (candump
  // dropped frames). The first such line and the two counters.
  uint64_t command_gaps = 0;
  std::size_t gap_line = 0;
  uint8_t gap_from = 0, gap_to = 0;
  app::TaskCounters task{};  // the replayed task's counters at the end
};

inline constexpr std::size_t kMaxListed = 10;

// What the task is configured with: the scenario's controller side and the
// firmware's options (config::LawConfigFor, node id, the start it takes).
struct ReplaySetup {
  app::ControlTaskConfig task{};
};

template <typename S>
[[nodiscard]] ReplayReport Replay(const CandumpLog& log, const ReplaySetup& setup);

extern template ReplayReport Replay<double>(const CandumpLog&, const ReplaySetup&);
extern template ReplayReport Replay<float>(const CandumpLog&, const ReplaySetup&);
extern template ReplayReport Replay<fixed::ControlFixed>(const CandumpLog&, const ReplaySetup&);

/// Counts one Command compared (recorded, replayed: null when absent) in `r`,
/// and keeps the first difference, at `period`.
void CompareCommand(ReplayReport& r, const LoggedFrame* recorded,
                    const protocol::CanFrame* replayed, uint32_t period);

/// For each frame of the log: the firmware wakes up (Poll, ServiceLockstep)
/// after it.
[[nodiscard]] std::vector<bool> WakePoints(const CandumpLog& log, uint8_t node);

// The record's lockstep batches for an image that replays them (hil-replay
// --sil, firmware/platform/stm32/images/replay_main.cpp): one line per frame
// fed ("ID#DATA"), "." at each wake-up, and the recorded Commands in order.
struct Batches {
  std::string text;
  std::vector<const LoggedFrame*> recorded;
};
[[nodiscard]] Batches LockstepBatches(const CandumpLog& log, uint8_t node);

// One "." answered by the image: the Command it sent (if any) and the
// period its task stepped on.
struct Answer {
  bool command = false;
  protocol::CanFrame frame{};
  uint32_t step = 0;
};
/// The image's Commands compared with the recorded ones, in order.
[[nodiscard]] ReplayReport CompareAnswers(const Batches& batches,
                                          const std::vector<Answer>& answers, int64_t start_ns);

/// "u = ... N·m, counter c, echo e, flags 0x.., digest 0x.." of a Command
/// frame, or the decode status if it is not a valid one.
[[nodiscard]] std::string DescribeCommand(const protocol::CanFrame& frame);

}  // namespace hil::replay
