#include "firmware/platform/linux/replay/sil_replay.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace hil::replay {
namespace {

using Run = host::Result<SilRun>;

Run Fail(const std::string& image, const std::string& reason) {
  return Run::Fail(host::Error{image, "", reason});
}

// "'text'" for sh -c, single quotes escaped.
std::string Quoted(const std::string& text) {
  std::string q = "'";
  for (const char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// One console line of the image into `run`; false if it is an answer that
// does not parse.
bool ParseLine(const std::string& line, SilRun& run) {
  char name[64] = {}, scalar[16] = {};
  if (std::sscanf(line.c_str(), "[hil-replay] scenario %63s scalar %15s", name, scalar) == 2) {
    run.scenario = name;
    run.scalar = scalar;
    return true;
  }
  if (line.rfind("replay ", 0) != 0) return true;  // banner, counters, stack report
  char frame[32] = {};
  unsigned step = 0;
  if (std::sscanf(line.c_str(), "replay %31s %u", frame, &step) != 2) return false;
  Answer a;
  a.step = step;
  if (std::strcmp(frame, "-") != 0) {
    auto log = ParseCandump(std::string("(0.0) sil ") + frame + "\n", "image");
    if (!log || log->frames.size() != 1) return false;
    a.command = true;
    a.frame = log->frames[0].frame;
  }
  run.answers.push_back(a);
  return true;
}

}  // namespace

Run RunSilImage(const std::string& run_qemu, const std::string& image, const Batches& batches) {
  char path[] = "/tmp/hil-replay-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return Fail(image, "cannot write the batch file in /tmp");
  const bool written = write(fd, batches.text.data(), batches.text.size()) ==
                       static_cast<ssize_t>(batches.text.size());
  close(fd);
  if (!written) {
    unlink(path);
    return Fail(image, "cannot write the batch file in /tmp");
  }
  const std::string command =
      Quoted(run_qemu) + " --timeout 1800 " + Quoted(image) + " in=" + std::string(path);
  const auto began = std::chrono::steady_clock::now();
  std::FILE* out = popen(command.c_str(), "r");
  if (out == nullptr) {
    unlink(path);
    return Fail(image, "cannot run " + run_qemu);
  }
  SilRun run;
  std::string line, bad;
  for (int c; (c = std::fgetc(out)) != EOF;) {
    if (c != '\n') {
      line += static_cast<char>(c);
      continue;
    }
    if (!ParseLine(line, run) && bad.empty()) bad = line;
    line.clear();
  }
  const int status = pclose(out);
  unlink(path);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return Fail(image, "the image (" + run_qemu + ") exited " +
                           std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  }
  if (run.scenario.empty())
    return Fail(image, "no '[hil-replay] scenario' banner: not a replay image");
  if (!bad.empty()) return Fail(image, "an answer that does not parse: '" + bad + "'");
  return Run::Ok(std::move(run));
}

}  // namespace hil::replay
