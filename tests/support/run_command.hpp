// Runs a shell command for the tests of the command-line programs. Test-only.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace hil::testing {

// Runs `cmd` through the shell; returns its exit status (-1 if it did not
// exit normally) and appends its stdout and stderr, merged, to *output.
inline int RunCommand(const std::string& cmd, std::string* output) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) *output += buf;
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace hil::testing
