#include "common/host/stop_signal.hpp"

namespace hil::host {

volatile std::sig_atomic_t g_stop_signal = 0;

namespace {
void OnStopSignal(int) { g_stop_signal = 1; }
}  // namespace

void InstallStopSignal() {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
}

}  // namespace hil::host
