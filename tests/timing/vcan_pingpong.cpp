// vcan-pingpong: the transport's floor. Two processes on one CAN interface:
// the parent sends an 8-byte frame (id 0x7A0), the child echoes it (id 0x7A2)
// as soon as it reads it; N rounds, one every --interval-us (default 1000, the
// control loop's pace; 0 = back to back).
//
// Default (minimal) mode, the floor the control loop is compared with: one
// write and one blocking recvmsg per side per round, no poll, no clock read
// on the echo side; the parent reads the clock once per round, just before
// its write. Reported per round:
//   rtt       that clock read → kernel receive stamp of the echo (the same
//             definition as hil-plant's command latency: clock read before the
//             State is sent → kernel receive stamp of the Command)
// and round_trips_per_s (rounds / wall time of the loop; with --interval-us 0
// the lockstep throughput floor).
//
// --rich: the former measurement, poll + timed reads + clock reads, two
// frames per echo (the echo reports its residence). Reported per round:
//   rtt_user  parent send → parent has read the echo (user space to user space)
//   rtt_wire  parent's send call returned → kernel receive stamp of the echo,
//             minus the child's residence (kernel receive stamp → its send call
//             returned): the two one-way trips, send returned → kernel receive,
//             as the closed loop's transport estimate (tools/internal/timing-check) is
//             defined (hil-firmware and hil-plant stamp right after Send()).
// Prints min/p50/p99/p99.9/max [µs] of both, optionally as JSON (--json FILE).
//
//   vcan-pingpong [--iface vcan0] [--rounds N] [--interval-us US] [--rt]
//                 [--priority N] [--json FILE] [--rich]
// Exit: 0 ok, 2 bad arguments, 3 socket error, 4 timeout (an echo lost).
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

namespace {

// Ping, its echo, and the echo's report (the child's residence, sent after
// the echo so that it can include the echo's own send call).
constexpr canid_t kPingId = 0x7A0, kPongId = 0x7A2, kReportId = 0x7A3;
constexpr uint32_t kStopSeq = 0xFFFFFFFFu;  // sequence number that ends the echo

int64_t Now(clockid_t c = CLOCK_MONOTONIC) {
  timespec ts{};
  clock_gettime(c, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

int OpenSocket(const char* iface, canid_t listen_id, canid_t listen_mask) {
  const int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) {
    std::fprintf(stderr, "vcan-pingpong: socket(PF_CAN): %s\n", std::strerror(errno));
    return -1;
  }
  can_filter f{listen_id, listen_mask | CAN_EFF_FLAG | CAN_RTR_FLAG};
  setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, &f, sizeof f);
  const int on = 1;
  setsockopt(s, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(iface));
  if (addr.can_ifindex == 0 || bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    std::fprintf(stderr, "vcan-pingpong: bind %s: %s\n", iface, std::strerror(errno));
    close(s);
    return -1;
  }
  return s;
}

bool ReadBlocking(int s, can_frame& f, int64_t* stamp_ns);

// Reads one frame within timeout_ms (poll, then recvmsg); kernel receive
// stamp (CLOCK_REALTIME) into *stamp_ns.
bool Read(int s, can_frame& f, int64_t* stamp_ns, int timeout_ms) {
  pollfd p{s, POLLIN, 0};
  if (poll(&p, 1, timeout_ms) <= 0) return false;
  return ReadBlocking(s, f, stamp_ns);
}

// One blocking recvmsg; the kernel receive stamp (CLOCK_REALTIME, 0 if none).
bool ReadBlocking(int s, can_frame& f, int64_t* stamp_ns) {
  char ctrl[CMSG_SPACE(sizeof(timespec))];
  iovec iov{&f, sizeof f};
  msghdr m{};
  m.msg_iov = &iov;
  m.msg_iovlen = 1;
  m.msg_control = ctrl;
  m.msg_controllen = sizeof ctrl;
  if (recvmsg(s, &m, 0) != static_cast<ssize_t>(sizeof f)) return false;
  *stamp_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&m); c; c = CMSG_NXTHDR(&m, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      *stamp_ns = static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
    }
  }
  return true;
}

void RealTime(bool rt, int priority) {
  if (!rt) return;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) std::perror("vcan-pingpong: mlockall");
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) std::perror("vcan-pingpong: SCHED_FIFO");
}

[[noreturn]] void Echo(const char* iface, bool rt, int priority) {
  RealTime(rt, priority);
  const int s = OpenSocket(iface, kPingId, CAN_SFF_MASK);
  if (s < 0) _exit(3);
  const int64_t offset = Now(CLOCK_REALTIME) - Now();
  can_frame f{};
  int64_t stamp = 0;
  while (Read(s, f, &stamp, 10000)) {
    uint32_t seq = 0;
    std::memcpy(&seq, &f.data[0], 4);
    if (seq == kStopSeq) _exit(0);
    const int64_t rx = stamp ? stamp - offset : Now();
    f.can_id = kPongId;
    if (write(s, &f, sizeof f) != static_cast<ssize_t>(sizeof f)) _exit(3);
    // Residence: kernel receive stamp → the echo's send call returned [ns].
    const uint32_t residence = static_cast<uint32_t>(std::max<int64_t>(0, Now() - rx));
    f.can_id = kReportId;
    std::memcpy(&f.data[4], &residence, 4);
    if (write(s, &f, sizeof f) != static_cast<ssize_t>(sizeof f)) _exit(3);
  }
  _exit(4);
}

// Blocking reads end after this long without a frame (SO_RCVTIMEO, set once).
void SetReceiveTimeout(int s, int seconds) {
  timeval tv{seconds, 0};
  setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
}

// Minimal echo: one blocking recvmsg, one write per round; no clock.
[[noreturn]] void EchoMinimal(const char* iface, bool rt, int priority) {
  RealTime(rt, priority);
  const int s = OpenSocket(iface, kPingId, CAN_SFF_MASK);
  if (s < 0) _exit(3);
  SetReceiveTimeout(s, 10);
  can_frame f{};
  int64_t stamp = 0;
  while (ReadBlocking(s, f, &stamp)) {
    uint32_t seq = 0;
    std::memcpy(&seq, &f.data[0], 4);
    if (seq == kStopSeq) _exit(0);
    f.can_id = kPongId;
    if (write(s, &f, sizeof f) != static_cast<ssize_t>(sizeof f)) _exit(3);
  }
  _exit(4);
}

struct Stats {
  double min, p50, p99, p999, max;
};

Stats Summarize(std::vector<int64_t> v) {
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))] / 1e3;
  };
  return {v.front() / 1e3, q(0.5), q(0.99), q(0.999), v.back() / 1e3};
}

}  // namespace

int main(int argc, char** argv) {
  std::string iface = "vcan0", json;
  long rounds = 10000, interval_us = 1000;
  bool rt = false, rich = false;
  int priority = 80;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--iface" && has) {
      iface = argv[++i];
    } else if (a == "--rounds" && has) {
      rounds = std::atol(argv[++i]);
    } else if (a == "--interval-us" && has) {
      interval_us = std::atol(argv[++i]);
    } else if (a == "--rt") {
      rt = true;
    } else if (a == "--rich") {
      rich = true;
    } else if (a == "--priority" && has) {
      priority = std::atoi(argv[++i]);
    } else if (a == "--json" && has) {
      json = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: vcan-pingpong [--iface vcan0] [--rounds N] [--interval-us US] [--rt]\n"
                   "                     [--priority N] [--json FILE] [--rich]\n");
      return 2;
    }
  }
  if (rounds < 1 || interval_us < 0 || priority < 1 || priority > 99) return 2;

  const int s = OpenSocket(iface.c_str(), kPongId, CAN_SFF_MASK & ~1u);  // pong + report
  if (s < 0) return 3;
  const pid_t child = fork();
  if (child == 0) {
    if (rich) Echo(iface.c_str(), rt, priority);
    EchoMinimal(iface.c_str(), rt, priority);
  }
  RealTime(rt, priority);
  usleep(200000);  // let the child bind

  std::vector<int64_t> user, wire;
  user.reserve(static_cast<std::size_t>(rounds));
  wire.reserve(static_cast<std::size_t>(rounds));
  const int64_t offset = Now(CLOCK_REALTIME) - Now();
  int64_t next = Now() + interval_us * 1000;
  int status = 0;
  if (!rich) SetReceiveTimeout(s, 2);
  const int64_t began = Now();
  for (long k = 0; k < rounds; ++k) {
    if (interval_us > 0) {
      timespec ts{static_cast<time_t>(next / 1000000000LL), static_cast<long>(next % 1000000000LL)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      next += interval_us * 1000;
      const int64_t now = Now();
      if (next <= now) next = now + interval_us * 1000;  // skip, no burst
    }
    can_frame f{};
    f.can_id = kPingId;
    f.len = 8;
    const uint32_t seq = static_cast<uint32_t>(k);
    std::memcpy(&f.data[0], &seq, 4);
    const int64_t sent = Now();
    if (!rich) {  // one write, one blocking read
      can_frame r{};
      int64_t stamp = 0;
      bool got = false;
      if (write(s, &f, sizeof f) != static_cast<ssize_t>(sizeof f)) {
        std::fprintf(stderr, "vcan-pingpong: write: %s\n", std::strerror(errno));
        status = 3;
        break;
      }
      while (!got && ReadBlocking(s, r, &stamp)) {
        uint32_t rseq = 0;
        std::memcpy(&rseq, &r.data[0], 4);
        got = rseq == seq && r.can_id == kPongId;
      }
      if (!got) {
        std::fprintf(stderr, "vcan-pingpong: echo of round %ld lost (2 s)\n", k);
        status = 4;
        break;
      }
      user.push_back((stamp ? stamp - offset : Now()) - sent);
      continue;
    }
    if (write(s, &f, sizeof f) != static_cast<ssize_t>(sizeof f)) {
      std::fprintf(stderr, "vcan-pingpong: write: %s\n", std::strerror(errno));
      status = 3;
      break;
    }
    const int64_t sent_after = Now();  // the loop's round trip starts here too
    can_frame r{};
    int64_t stamp = 0, back = 0, echo_stamp = 0;
    bool got = false, reported = false;
    uint32_t residence = 0;
    while (!reported && Read(s, r, &stamp, 2000)) {
      uint32_t rseq = 0;
      std::memcpy(&rseq, &r.data[0], 4);
      if (rseq != seq) continue;
      if (r.can_id == kPongId && !got) {
        back = Now();
        echo_stamp = stamp;
        got = true;
      } else if (r.can_id == kReportId && got) {
        std::memcpy(&residence, &r.data[4], 4);
        reported = true;
      }
    }
    if (!reported) {
      std::fprintf(stderr, "vcan-pingpong: echo of round %ld lost (2 s)\n", k);
      status = 4;
      break;
    }
    user.push_back(back - sent);
    const int64_t rx = echo_stamp ? echo_stamp - offset : back;
    wire.push_back(rx - sent_after - static_cast<int64_t>(residence));
  }
  can_frame stop{};
  stop.can_id = kPingId;
  stop.len = 8;
  std::memcpy(&stop.data[0], &kStopSeq, 4);
  (void)!write(s, &stop, sizeof stop);
  const double wall_s = static_cast<double>(Now() - began) * 1e-9;
  int wstatus = 0;
  waitpid(child, &wstatus, 0);
  if (user.empty()) return status ? status : 4;
  if (wire.empty()) wire = user;  // minimal mode: one figure

  const Stats u = Summarize(user), w = Summarize(wire);
  const double per_s = static_cast<double>(user.size()) / wall_s;
  std::printf("vcan-pingpong: %s, %zu rounds every %ld us%s, %s mode, %.0f round trips/s\n",
              iface.c_str(), user.size(), interval_us, rt ? ", SCHED_FIFO + mlockall" : "",
              rich ? "rich" : "minimal", per_s);
  if (!rich) {
    std::printf("  rtt [us]: min %.1f p50 %.1f p99 %.1f p99.9 %.1f max %.1f\n", u.min, u.p50,
                u.p99, u.p999, u.max);
  } else {
    std::printf("  rtt_user [us]: min %.1f p50 %.1f p99 %.1f p99.9 %.1f max %.1f\n", u.min,
                u.p50, u.p99, u.p999, u.max);
    std::printf("  rtt_wire [us]: min %.1f p50 %.1f p99 %.1f p99.9 %.1f max %.1f\n", w.min,
                w.p50, w.p99, w.p999, w.max);
  }
  if (!json.empty()) {
    FILE* out = std::fopen(json.c_str(), "w");
    if (!out) {
      std::perror(json.c_str());
      return 1;
    }
    auto obj = [&](const char* name, const Stats& x, const char* tail) {
      std::fprintf(out,
                   "  \"%s\": {\"min_us\": %.3f, \"p50_us\": %.3f, \"p99_us\": %.3f, "
                   "\"p999_us\": %.3f, \"max_us\": %.3f}%s\n",
                   name, x.min, x.p50, x.p99, x.p999, x.max, tail);
    };
    std::fprintf(out,
                 "{\n  \"rounds\": %zu,\n  \"interval_us\": %ld,\n  \"rt\": %s,\n"
                 "  \"mode\": \"%s\",\n  \"round_trips_per_s\": %.3f,\n",
                 user.size(), interval_us, rt ? "true" : "false", rich ? "rich" : "minimal", per_s);
    obj("rtt", u, ",");
    obj("rtt_user", u, ",");
    obj("rtt_wire", w, "");
    std::fprintf(out, "}\n");
    std::fclose(out);
  }
  return status;
}
