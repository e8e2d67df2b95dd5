// Copyright the hil_bench authors.
#include "common/host/socketcan_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace hil::host {
namespace {

// Bounded work per Receive(): error frames and ignored frames are skipped, but
// a storm of them must not keep the control task in here.
constexpr int kMaxSkippedPerReceive = 64;

// Only 11-bit data frames match: the EFF and RTR flag bits are part of every
// filter's mask and clear in its id.
constexpr canid_t kStandardDataOnly = CAN_EFF_FLAG | CAN_RTR_FLAG;

// One step of Open(): a code, the errno behind it and a one-line message
// (a fixed buffer: a step allocates nothing).
struct OpenAttempt {
  SocketCanErrc code = SocketCanErrc::kOk;
  int sys_errno = 0;
  std::array<char, 224> message{};

  [[nodiscard]] bool ok() const { return code == SocketCanErrc::kOk; }
};

[[gnu::format(printf, 3, 4)]] OpenAttempt MakeError(SocketCanErrc code, int sys_errno,
                                                       const char* fmt, ...) {
  OpenAttempt error;
  error.code = code;
  error.sys_errno = sys_errno;
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(error.message.data(), error.message.size(), fmt, args);
  va_end(args);
  return error;
}

bool IsNoCanErrno(int e) {
  return e == EAFNOSUPPORT || e == EPROTONOSUPPORT || e == ESOCKTNOSUPPORT;
}

uint64_t ToNs(const timespec& ts) {
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

}  // namespace

const char* ToString(SocketCanErrc code) {
  switch (code) {
    case SocketCanErrc::kOk:
      return "ok";
    case SocketCanErrc::kAlreadyOpen:
      return "already open";
    case SocketCanErrc::kBadArgument:
      return "bad argument";
    case SocketCanErrc::kNoCanSupport:
      return "no CAN support in this kernel";
    case SocketCanErrc::kPermission:
      return "permission denied";
    case SocketCanErrc::kNoSuchInterface:
      return "no such interface";
    case SocketCanErrc::kNotCanInterface:
      return "not a CAN interface";
    case SocketCanErrc::kInterfaceDown:
      return "interface down";
    case SocketCanErrc::kSocketFailed:
      return "socket failed";
    case SocketCanErrc::kSetOptionFailed:
      return "setsockopt failed";
    case SocketCanErrc::kBindFailed:
      return "bind failed";
  }
  return "?";
}

SocketCanBus::~SocketCanBus() { Close(); }

void SocketCanBus::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  round_ended_ = false;
  batch_count_ = batch_next_ = 0;
  receive_timeout_ns_ = -2;
}

namespace {

OpenAttempt CheckOptions(const SocketCanOptions& options, const char* name) {
  const std::size_t name_length = std::strlen(name);
  if (name_length == 0 || name_length >= IFNAMSIZ) {
    return MakeError(SocketCanErrc::kBadArgument, 0,
                     "CAN interface name '%s' is empty or longer than %d characters", name,
                     IFNAMSIZ - 1);
  }
  if (options.filter_count > SocketCanBus::kMaxFilters ||
      (options.filter_count > 0 && options.filters == nullptr)) {
    return MakeError(SocketCanErrc::kBadArgument, 0, "%zu receive filters (at most %zu)",
                     options.filter_count, SocketCanBus::kMaxFilters);
  }
  return OpenAttempt{};
}

// A blocking raw CAN socket: Receive/Send pass MSG_DONTWAIT, WaitReadable
// blocks with SO_RCVTIMEO. fd < 0 with the reason on failure.
OpenAttempt OpenRawSocket(int& fd) {
  fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd >= 0) return OpenAttempt{};
  const int e = errno;
  if (IsNoCanErrno(e)) {
    return MakeError(SocketCanErrc::kNoCanSupport, e,
                     "this kernel has no CAN (socket(PF_CAN, SOCK_RAW, CAN_RAW): %s); "
                     "run through tools/vcan, e.g. tools/vcan exec -- COMMAND",
                     std::strerror(e));
  }
  if (e == EPERM || e == EACCES) {
    return MakeError(SocketCanErrc::kPermission, e,
                     "not allowed to open a raw CAN socket (%s); run as root or with "
                     "CAP_NET_RAW",
                     std::strerror(e));
  }
  return MakeError(SocketCanErrc::kSocketFailed, e, "socket(PF_CAN): %s", std::strerror(e));
}

ifreq Request(const char* name) {
  ifreq r{};
  std::memcpy(r.ifr_name, name, std::strlen(name) + 1);  // length checked by CheckOptions
  return r;
}

// The interface exists, is CAN and is up; its index in `ifindex`.
OpenAttempt CheckInterface(int fd, const char* name, int& ifindex) {
  ifreq ifr = Request(name);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int e = errno;
    return MakeError(SocketCanErrc::kNoSuchInterface, e,
                     "no network interface '%s' (%s); create it with 'tools/vcan up' or "
                     "run through 'tools/vcan exec -- COMMAND'",
                     name, std::strerror(e));
  }
  ifindex = ifr.ifr_ifindex;
  ifreq hw = Request(name);
  if (::ioctl(fd, SIOCGIFHWADDR, &hw) == 0 && hw.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    return MakeError(SocketCanErrc::kNotCanInterface, ENODEV,
                     "'%s' is not a CAN interface (link type %d)", name, hw.ifr_hwaddr.sa_family);
  }
  ifreq flags = Request(name);
  if (::ioctl(fd, SIOCGIFFLAGS, &flags) == 0 && (flags.ifr_flags & IFF_UP) == 0) {
    return MakeError(SocketCanErrc::kInterfaceDown, ENETDOWN,
                     "CAN interface '%s' is down; bring it up with 'ip link set %s up'", name,
                     name);
  }
  return OpenAttempt{};
}

OpenAttempt SetOption(int fd, const char* name, int level, int option, const void* value,
                         socklen_t size, const char* what) {
  if (::setsockopt(fd, level, option, value, size) == 0) return OpenAttempt{};
  const int e = errno;
  return MakeError(SocketCanErrc::kSetOptionFailed, e, "setsockopt(%s) on '%s': %s", what, name,
                   std::strerror(e));
}

// Receive filters (11-bit data frames only), error frames, kernel receive
// time stamps, drop counts and buffer sizes.
OpenAttempt ConfigureSocket(int fd, const char* name, const SocketCanOptions& options) {
  std::array<can_filter, SocketCanBus::kMaxFilters> filters{};
  std::size_t filter_count = options.filter_count;
  for (std::size_t i = 0; i < filter_count; ++i) {
    filters[i].can_id = options.filters[i].id & CAN_SFF_MASK;
    filters[i].can_mask = (options.filters[i].mask & CAN_SFF_MASK) | kStandardDataOnly;
  }
  if (filter_count == 0) {  // everything, as long as it is an 11-bit data frame
    filters[0].can_id = 0;
    filters[0].can_mask = kStandardDataOnly;
    filter_count = 1;
  }
  OpenAttempt error =
      SetOption(fd, name, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                static_cast<socklen_t>(filter_count * sizeof(can_filter)), "CAN_RAW_FILTER");
  const can_err_mask_t err_mask = options.receive_error_frames ? CAN_ERR_MASK : 0;
  const int on = 1;
  if (error.ok()) {
    error = SetOption(fd, name, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask,
                      "CAN_RAW_ERR_FILTER");
  }
  if (error.ok()) {
    error = SetOption(fd, name, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS");
  }
  if (error.ok()) {
    error = SetOption(fd, name, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "SO_RXQ_OVFL");
  }
  if (error.ok() && options.receive_buffer_bytes > 0) {
    error = SetOption(fd, name, SOL_SOCKET, SO_RCVBUF, &options.receive_buffer_bytes,
                      sizeof(int), "SO_RCVBUF");
  }
  if (error.ok() && options.send_buffer_bytes > 0) {
    error = SetOption(fd, name, SOL_SOCKET, SO_SNDBUF, &options.send_buffer_bytes, sizeof(int),
                      "SO_SNDBUF");
  }
  return error;
}

OpenAttempt Bind(int fd, const char* name, int ifindex) {
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0) {
    return OpenAttempt{};
  }
  const int e = errno;
  return MakeError(SocketCanErrc::kBindFailed, e, "bind to CAN interface '%s': %s", name,
                   std::strerror(e));
}

// Every step of Open() up to a bound socket, in `fd` on success (closed
// again after any failure past socket()).
OpenAttempt OpenBound(const SocketCanOptions& options, bool already_open, int& fd) {
  if (already_open) {
    return MakeError(SocketCanErrc::kAlreadyOpen, 0, "SocketCAN bus is already open");
  }
  const char* name = options.interface != nullptr ? options.interface : "";
  OpenAttempt error = CheckOptions(options, name);
  if (!error.ok()) return error;
  error = OpenRawSocket(fd);
  if (!error.ok()) return error;
  int ifindex = 0;
  error = CheckInterface(fd, name, ifindex);
  if (error.ok()) error = ConfigureSocket(fd, name, options);
  if (error.ok()) error = Bind(fd, name, ifindex);
  if (!error.ok()) {
    ::close(fd);
    fd = -1;
  }
  return error;
}

}  // namespace

Status SocketCanBus::Open(const SocketCanOptions& options) {
  int fd = -1;
  const OpenAttempt attempt = OpenBound(options, fd_ >= 0, fd);
  open_error_ = attempt.code;
  open_errno_ = attempt.sys_errno;
  if (!attempt.ok()) return Status(Error{"", "", attempt.message.data()});
  fd_ = fd;
  stats_ = bus::BusStats{};
  socket_drops_ = 0;
  controller_overflows_ = 0;
  system_calls_ = 0;
  last_send_errno_ = 0;
  last_receive_errno_ = 0;
  return Status();
}

bool SocketCanBus::DoReceive(protocol::CanFrame& frame) {
  if (fd_ < 0) return false;
  if (round_ended_) {  // act on the frame(s) read; the next wait or Receive() reads the rest
    round_ended_ = false;
    return false;
  }
  return ReceiveBatched(frame);
}

namespace {

// Room for SCM_TIMESTAMPNS (timespec) and SO_RXQ_OVFL (uint32_t).
constexpr std::size_t kControlBytes = CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(uint32_t));
static_assert(kControlBytes <= 64, "SocketCanBus::kBatchControlBytes too small");

}  // namespace

// One received datagram: `n` bytes of `raw` with its control messages.
// True if it is a frame for the caller (then in `frame`); error frames and
// frames that are not 11-bit classic data frames are counted and dropped.
bool SocketCanBus::Accept(const can_frame& raw, ssize_t n, msghdr& msg,
                          protocol::CanFrame& frame) {
  uint64_t timestamp_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      timestamp_ns = ToNs(ts);
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(&socket_drops_, CMSG_DATA(c), sizeof socket_drops_);
    }
  }
  stats_.rx_overruns = socket_drops_ + controller_overflows_;

  if (n != static_cast<ssize_t>(CAN_MTU)) {  // CAN FD/XL or truncated: not ours
    ++stats_.rx_ignored;
    return false;
  }
  if ((raw.can_id & CAN_ERR_FLAG) != 0) {
    ++stats_.rx_error_frames;
    stats_.last_error_class = raw.can_id & CAN_ERR_MASK;
    if ((raw.can_id & CAN_ERR_CRTL) != 0 && (raw.data[1] & (CAN_ERR_CRTL_RX_OVERFLOW)) != 0) {
      ++controller_overflows_;
      stats_.rx_overruns = socket_drops_ + controller_overflows_;
    }
    return false;
  }
  if ((raw.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) != 0 || raw.len > CAN_MAX_DLEN) {
    ++stats_.rx_ignored;
    return false;
  }
  frame.id = raw.can_id & CAN_SFF_MASK;
  frame.dlc = raw.len;
  frame.data = {};
  std::memcpy(frame.data.data(), raw.data, raw.len);
  frame.rx_timestamp_ns = timestamp_ns;
  ++stats_.rx;
  return true;
}

// One recvmmsg into the batch: up to kBatch queued frames. `flags`
// MSG_DONTWAIT returns at once; MSG_WAITFORONE blocks (SO_RCVTIMEO) for the
// first frame and then takes, without waiting, whatever else is queued.
// Returns the number of datagrams read (0 on timeout, empty queue or error).
std::size_t SocketCanBus::FillBatch(int flags) {
  batch_count_ = batch_next_ = 0;
  for (std::size_t i = 0; i < kBatch; ++i) {
    batch_iov_[i] = iovec{&batch_raw_[i], sizeof(can_frame)};
    msghdr& msg = batch_headers_[i].msg_hdr;
    msg = msghdr{};
    msg.msg_iov = &batch_iov_[i];
    msg.msg_iovlen = 1;
    msg.msg_control = batch_control_[i].bytes;
    msg.msg_controllen = sizeof batch_control_[i].bytes;
  }
  ++system_calls_;
  const int got = ::recvmmsg(fd_, batch_headers_.data(), kBatch, flags, nullptr);
  if (got <= 0) {
    if (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      last_receive_errno_ = errno;
    }
    batch_short_ = true;
    return 0;
  }
  batch_count_ = static_cast<std::size_t>(got);
  batch_short_ = batch_count_ < kBatch;
  return batch_count_;
}

// The frames of the batch, one per call; a full batch is refilled without
// waiting (a backlog is drained, never served one frame per period). A batch
// that did not fill up emptied the queue: the round ends after its last frame
// (the next call returns false without a system call), so a Poll() loop costs
// no system call beyond the wait's, not one per frame plus an EAGAIN.
bool SocketCanBus::ReceiveBatched(protocol::CanFrame& frame) {
  for (int refills = 0; refills < kMaxSkippedPerReceive; ++refills) {
    while (batch_next_ < batch_count_) {
      const std::size_t i = batch_next_++;
      msghdr& msg = batch_headers_[i].msg_hdr;
      if (Accept(batch_raw_[i], static_cast<ssize_t>(batch_headers_[i].msg_len), msg, frame)) {
        if (batch_next_ == batch_count_ && batch_short_) {
          round_ended_ = true;
          batch_count_ = batch_next_ = 0;
        }
        return true;
      }
    }
    if (batch_short_ && batch_count_ > 0) {  // the queue was empty after this batch
      batch_count_ = batch_next_ = 0;
      return false;
    }
    if (FillBatch(MSG_DONTWAIT) == 0) return false;
  }
  return false;
}

bool SocketCanBus::DoSend(const protocol::CanFrame& frame) {
  if (fd_ < 0 || !bus::IsValidClassicFrame(frame)) {
    ++stats_.tx_errors;
    last_send_errno_ = fd_ < 0 ? EBADF : EINVAL;
    return false;
  }
  can_frame raw{};
  raw.can_id = frame.id;
  raw.len = frame.dlc;
  std::memcpy(raw.data, frame.data.data(), frame.dlc);
  ++system_calls_;
  const ssize_t n = ::send(fd_, &raw, sizeof raw, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof raw)) {
    ++stats_.tx;
    return true;
  }
  const int e = n < 0 ? errno : EIO;
  last_send_errno_ = e;
  if (e == ENOBUFS || e == EAGAIN || e == EWOULDBLOCK) {
    ++stats_.tx_dropped_enobufs;
  } else {
    ++stats_.tx_errors;
  }
  return false;
}

// Waits with one blocking recvmmsg(MSG_WAITFORONE) under SO_RCVTIMEO rather
// than poll() + recvmsg: the frame that ends the wait, and every frame queued
// behind it, are kept for the next Receive() calls. One system call per wait,
// where syscalls are expensive (User-Mode Linux: ~50 us each), and a process
// that was not scheduled for a while reads its whole backlog at once (it acts
// on the newest State, not on one stale State per period).
bool SocketCanBus::DoWaitReadable(int64_t timeout_ns) {
  if (fd_ < 0) return false;
  round_ended_ = false;
  if (batch_next_ < batch_count_) return true;  // frames of the last batch still to hand out
  if (timeout_ns == 0) return FillBatch(MSG_DONTWAIT) > 0;
  if (timeout_ns != receive_timeout_ns_) {
    timeval tv{};  // {0, 0}: wait forever
    if (timeout_ns > 0) {
      tv.tv_sec = static_cast<time_t>(timeout_ns / 1000000000LL);
      tv.tv_usec = static_cast<suseconds_t>((timeout_ns % 1000000000LL) / 1000);
      if (tv.tv_sec == 0 && tv.tv_usec == 0) tv.tv_usec = 1;
    }
    ++system_calls_;
    if (::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) != 0) return false;
    receive_timeout_ns_ = timeout_ns;
  }
  return FillBatch(MSG_WAITFORONE) > 0;
}

bus::BusStats SocketCanBus::DoStats() const { return stats_; }

}  // namespace hil::host
