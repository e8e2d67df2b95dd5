// The exit codes of every host program (hil-sim, hil-firmware, hil-plant and
// the tools that wrap them). README and docs/architecture.md list them.
#pragma once

namespace hil::host {

enum class ExitCode : int {
  kOk = 0,
  kIoError = 1,       ///< an output could not be written
  kBadInput = 2,      ///< bad argument or scenario: the message names file, key and reason
  kBusError = 3,      ///< the CAN interface could not be opened or failed
  kPeerTimeout = 4,   ///< the peer never answered, went silent, or speaks another protocol
  kRunFailed = 5,     ///< the run did not do what it reports (a period went unanswered)
  kInterrupted = 130  ///< SIGINT/SIGTERM (128 + SIGINT, as shells report it)
};

[[nodiscard]] constexpr int ToInt(ExitCode c) { return static_cast<int>(c); }

}  // namespace hil::host
