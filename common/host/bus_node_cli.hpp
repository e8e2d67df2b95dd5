// Command-line flags shared by the two bus processes, hil-firmware and
// hil-plant, so that both spell and validate them the same way:
//   --iface NAME  --lockstep | --realtime  --rt  --priority 1..99
//   --start-timeout S  --peer-timeout S  --quiet
#pragma once

#include <cstdlib>
#include <string>

namespace hil::host {

struct BusNodeFlags {
  std::string iface = "vcan0";
  bool lockstep = true;
  bool rt = false;             // mlockall + SCHED_FIFO + prefaulted stack
  int priority = 80;           // SCHED_FIFO priority with --rt
  double start_timeout_s = 30.0;  // waiting for the peer before the run
  double peer_timeout_s = 10.0;   // peer silent this long during the run
  bool quiet = false;
};

// text is a whole number > 0 (>= 0 with allow_zero), nothing else.
[[nodiscard]] inline bool ParseNumber(const char* text, double& out, bool allow_zero = false) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0' && (allow_zero ? out >= 0.0 : out > 0.0);
}

enum class FlagResult { kNotMine, kTaken, kBad };

// If argv[i] is one of the shared flags, consumes it (and its value, moving i)
// into f. kBad: a shared flag with a missing or invalid value.
[[nodiscard]] inline FlagResult ParseBusNodeFlag(int argc, char** argv, int& i,
                                                 BusNodeFlags& f) {
  const std::string flag = argv[i];
  const bool has_value = i + 1 < argc;
  auto number = [&](double& dst) {
    return has_value && ParseNumber(argv[++i], dst) ? FlagResult::kTaken : FlagResult::kBad;
  };
  if (flag == "--iface") {
    if (!has_value) return FlagResult::kBad;
    f.iface = argv[++i];
    return FlagResult::kTaken;
  }
  if (flag == "--lockstep" || flag == "--realtime") {
    f.lockstep = flag == "--lockstep";
    return FlagResult::kTaken;
  }
  if (flag == "--rt") {
    f.rt = true;
    return FlagResult::kTaken;
  }
  if (flag == "--quiet") {
    f.quiet = true;
    return FlagResult::kTaken;
  }
  if (flag == "--priority") {
    double p = 0;
    if (number(p) != FlagResult::kTaken || p != static_cast<int>(p) || p < 1 || p > 99) {
      return FlagResult::kBad;
    }
    f.priority = static_cast<int>(p);
    return FlagResult::kTaken;
  }
  if (flag == "--start-timeout") return number(f.start_timeout_s);
  if (flag == "--peer-timeout") return number(f.peer_timeout_s);
  return FlagResult::kNotMine;
}

}  // namespace hil::host
