// Copyright the hil_bench authors.
//
// bus::CanBus on a Linux SocketCAN raw socket (vcan0, can0, ...).
//
//  - kernel receive filters (CAN_RAW_FILTER) for the ids this end consumes;
//    only 11-bit data frames pass (extended and remote frames never wake us)
//  - error frames (CAN_RAW_ERR_FILTER = all classes) are counted in
//    BusStats::rx_error_frames / last_error_class, never handed out as data
//  - MSG_DONTWAIT: Receive and Send never block; ENOBUFS/EAGAIN on send are
//    counted (tx_dropped_enobufs) and the frame is dropped, as a full
//    transmit mailbox would
//  - SO_TIMESTAMPNS: CanFrame::rx_timestamp_ns is the kernel's receive time,
//    CLOCK_REALTIME [ns]
//  - SO_RXQ_OVFL: frames the kernel dropped because our socket queue was full
//    are counted in rx_overruns
//  - WaitReadable: a blocking recvmsg under SO_RCVTIMEO; the frame that ends
//    the wait is held for the next Receive(), and that Receive() round ends
//    with it: the Receive() after it returns false without a system call
//    (no EAGAIN re-poll). Frames queued behind it are read by the next wait,
//    which returns at once. Steady state: one recvmsg per frame received.
//  - Receive() without a wait reads up to 8 queued frames with one recvmmsg
//    (MSG_DONTWAIT) and hands them out one per call; a batch that did not fill
//    up ends the round after its last frame, so a Poll() costs one call
//  - system_calls(): every recvmsg/send/setsockopt since Open(), so tests and
//    benchmarks can count them per period
//
// Open() reports errors as values (host::Status: a message that says what to
// do; the code and errno behind it in open_error()/open_errno()). Nothing
// allocates after Open(), nor in it unless it fails (the message).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include <linux/can.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/uio.h>

#include "common/bus/can_bus.hpp"
#include "common/error/error.hpp"

namespace hil::host {

enum class SocketCanErrc : uint8_t {
  kOk = 0,
  kAlreadyOpen = 1,
  kBadArgument = 2,      ///< interface name empty/too long, too many filters
  kNoCanSupport = 3,     ///< the kernel has no PF_CAN / CAN_RAW
  kPermission = 4,       ///< not allowed to open a raw CAN socket
  kNoSuchInterface = 5,  ///< no interface of that name
  kNotCanInterface = 6,  ///< the interface exists but is not CAN
  kInterfaceDown = 7,    ///< the interface is not up
  kSocketFailed = 8,     ///< socket() failed otherwise
  kSetOptionFailed = 9,  ///< a setsockopt() failed
  kBindFailed = 10,
};

struct SocketCanOptions {
  const char* interface = "vcan0";
  /// Ids to receive. None (count 0) receives every 11-bit data frame.
  const bus::IdFilter* filters = nullptr;
  std::size_t filter_count = 0;
  /// Receive (and count) error frames of every class.
  bool receive_error_frames = true;
  /// SO_RCVBUF / SO_SNDBUF [bytes]; 0 keeps the kernel's default.
  int receive_buffer_bytes = 0;
  int send_buffer_bytes = 0;
};

class SocketCanBus final : public bus::CanBus {
 public:
  static constexpr std::size_t kMaxFilters = 16;

  SocketCanBus() = default;
  ~SocketCanBus();

  /// Opens and binds the socket. On failure the bus stays closed and
  /// open_error() says why.
  [[nodiscard]] Status Open(const SocketCanOptions& options);
  void Close();

  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  /// Why the last Open() failed (kOk after a success), and the errno behind it.
  [[nodiscard]] SocketCanErrc open_error() const { return open_error_; }
  [[nodiscard]] int open_errno() const { return open_errno_; }
  /// The socket, for an epoll set; owned by the bus.
  [[nodiscard]] int fd() const { return fd_; }
  /// errno of the last failed Send() (0 if none failed).
  [[nodiscard]] int last_send_errno() const { return last_send_errno_; }
  /// errno of the last failed receive other than EAGAIN (0 if none).
  [[nodiscard]] int last_receive_errno() const { return last_receive_errno_; }
  /// System calls made on the socket since Open() (recvmsg, send, setsockopt).
  [[nodiscard]] uint64_t system_calls() const { return system_calls_; }

 private:
  bool DoReceive(protocol::CanFrame& frame) override;
  bool DoSend(const protocol::CanFrame& frame) override;
  bool DoWaitReadable(int64_t timeout_ns) override;
  bus::BusStats DoStats() const override;

  std::size_t FillBatch(int flags);
  bool ReceiveBatched(protocol::CanFrame& frame);
  bool Accept(const can_frame& raw, ssize_t n, msghdr& msg, protocol::CanFrame& frame);

  // Waits and receives read up to kBatch frames per recvmmsg.
  static constexpr std::size_t kBatch = 16;
  static constexpr std::size_t kBatchControlBytes = 64;  // timestamp + drop count cmsgs
  std::array<can_frame, kBatch> batch_raw_{};
  std::array<iovec, kBatch> batch_iov_{};
  std::array<mmsghdr, kBatch> batch_headers_{};
  struct alignas(cmsghdr) ControlBuffer {
    char bytes[kBatchControlBytes];
  };
  std::array<ControlBuffer, kBatch> batch_control_{};
  std::size_t batch_count_ = 0, batch_next_ = 0;
  bool batch_short_ = false;  // the last batch did not fill up: the queue was empty

  int fd_ = -1;
  SocketCanErrc open_error_ = SocketCanErrc::kOk;
  int open_errno_ = 0;
  bool round_ended_ = false;  // the wait's short batch was handed out: next Receive() is empty
  uint64_t system_calls_ = 0;
  int64_t receive_timeout_ns_ = -2;  // SO_RCVTIMEO currently set (-2: unknown)
  int last_send_errno_ = 0;
  int last_receive_errno_ = 0;
  uint32_t socket_drops_ = 0;          // SO_RXQ_OVFL: cumulative, from the kernel
  uint64_t controller_overflows_ = 0;  // error frames reporting an RX overflow
  bus::BusStats stats_{};
};

/// Human-readable name of an error code.
const char* ToString(SocketCanErrc code);

}  // namespace hil::host
