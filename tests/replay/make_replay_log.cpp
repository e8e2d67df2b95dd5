// make_replay_log SCENARIO OUT.log [DURATION_S] [double|float|fixed] [noise]:
// a lockstep run of SCENARIO written as a candump -L log (lockstep_record.hpp),
// for replay_cli_test.py. Exit 0 written, 1 the loop failed, 2 bad arguments.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "common/config/scenario.hpp"
#include "tests/replay/lockstep_record.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 6) {
    std::fprintf(stderr, "usage: %s SCENARIO OUT.log [DURATION_S] [SCALAR] [noise]\n", argv[0]);
    return 2;
  }
  const auto s = hil::config::LoadScenario(argv[1]);
  if (!s) {
    std::fprintf(stderr, "%s\n", s.error.Message().c_str());
    return 2;
  }
  hil::replay_test::RecordOptions o;
  if (argc > 3) o.duration_s = std::atof(argv[3]);
  if (argc > 4) {
    const auto kind = hil::host::ParseScalarKind(argv[4]);
    if (!kind) return 2;
    o.scalar = *kind;
  }
  o.noise = argc > 5 && std::string(argv[5]) == "noise";
  const std::string text = hil::replay_test::RecordLockstep(*s, o);
  if (text.empty()) return 1;
  std::ofstream out(argv[2], std::ios::binary);
  out << text;
  return out ? 0 : 1;
}
