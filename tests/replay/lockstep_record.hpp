// A lockstep run recorded as candump -L text without a bus: the firmware's
// ControlTask and the plant's LockstepPlant over the in-memory bus, the same
// loop as hil-sim's (hil_plant/sim/closed_loop.hpp), every frame on it logged
// in order with a time stamp of its period. Optionally with frames the
// firmware never receives or must reject mixed in (heartbeats, FaultInject,
// another node's State, extended / remote frames, a State with a bad CRC).
// The records tests/replay feeds to hil-replay.
#pragma once

#include <cstdint>
#include <string>

#include "common/config/scenario.hpp"
#include "common/host/scalar_kind.hpp"

namespace hil::replay_test {

struct RecordOptions {
  double duration_s = 2.0;  // [s]
  host::ScalarKind scalar = host::ScalarKind::kDouble;
  bool noise = false;  // every 100 periods: frames hil-replay must skip or reject
  uint16_t nonce = 0x5A17;
};

/// The run's candump -L text; "" if the loop failed (a State unanswered).
[[nodiscard]] std::string RecordLockstep(const config::Scenario& s, const RecordOptions& o);

}  // namespace hil::replay_test
