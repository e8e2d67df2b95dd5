// Compiled with arm-none-eabi-g++ by the protocol_compiles_for_cortex_m4 test:
// the protocol headers must build freestanding-style for the STM32F405
// (-fno-exceptions -fno-rtti, no host headers, warnings as errors).
#include "common/protocol/message_catalogue.hpp"  // first: builds on its own
#include "common/protocol/message_codec.hpp"

namespace hil::protocol {

int ProbeReceive(const CanFrame& frame, E2eChecker& checker, StateMsg& msg) {
  return static_cast<int>(Receive(frame, checker, msg));
}

bool ProbeEncode(CanFrame& frame) {
  return Encode(CommandMsg{1.0, 2, 3, kFwFlagOverrun}, 0, frame) == EncodeStatus::kOk &&
         Encode(Quantize(StateMsg{1.0, 2.0, 3}), 1, frame) == EncodeStatus::kOk;
}

}  // namespace hil::protocol
