// hil-replay --sil: the record's lockstep batches (replay.hpp) replayed by the
// STM32 replay image (firmware/platform/stm32/images/replay_main.cpp) under
// QEMU through tools/run-qemu: the batches go to a file the image reads over
// semihosting, and its answers ("replay ID#DATA STEP" / "replay - STEP") come
// back on its console. HOST-ONLY (a child process, a temporary file).
#pragma once

#include <string>
#include <vector>

#include "common/error/error.hpp"
#include "firmware/platform/linux/replay/replay.hpp"

namespace hil::replay {

// What the image said.
struct SilRun {
  std::string scenario;  // the scenario compiled into the image
  std::string scalar;    // its scalar (float, fixed)
  std::vector<Answer> answers;
  double wall_s = 0;  // QEMU included [s]
};

/// Runs `run_qemu IMAGE in=FILE` on the batches; an error names the image and
/// what went wrong (no banner, a line it cannot parse, a non-zero exit).
[[nodiscard]] host::Result<SilRun> RunSilImage(const std::string& run_qemu,
                                               const std::string& image, const Batches& batches);

}  // namespace hil::replay
