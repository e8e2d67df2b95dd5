// Run records written as the run goes, so that nothing recorded is lost when
// a process dies (docs/records.md). HOST-ONLY.
//
//   CsvFile       a CSV file appended in complete rows. It is written as
//                 PATH.part and renamed to PATH by Finish(): a file under its
//                 final name is always complete, and a killed run leaves
//                 PATH.part holding complete rows only (a write error cuts the
//                 file back to its last complete row).
//   RowWriter<R>  the periodic loop's end of it: rows leave the loop through a
//                 bounded single-producer single-consumer ring, preallocated
//                 and prefaulted before the loop (Push never allocates, never
//                 blocks, never makes a system call; a full ring counts the
//                 row as dropped), to a writer thread at normal priority that
//                 formats them (std::to_chars) and writes them out at least
//                 every kFlushEveryNs: at most ~kFlushEveryNs of rows are lost
//                 with the process. A writer that may block on the disk
//                 (hil-sim) also fdatasyncs as the file grows, so that the
//                 fsync at Finish waits for its tail only.
#pragma once

#include <pthread.h>
#include <sched.h>
#include <semaphore.h>
#include <time.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "common/error/error.hpp"

namespace hil::host {

/// Appends the shortest text that reads back as exactly `v` (std::to_chars:
/// round-trip exact, locale-free, no allocation); "nan"/"inf" when not finite.
/// Returns the end of the text; `end` bounds it.
inline char* AppendDouble(char* out, char* end, double v) {
  return std::to_chars(out, end, v).ptr;
}
inline char* AppendUint(char* out, char* end, uint64_t v) { return std::to_chars(out, end, v).ptr; }
inline char* AppendInt(char* out, char* end, int64_t v) { return std::to_chars(out, end, v).ptr; }

class CsvFile {
 public:
  static constexpr std::size_t kBufferBytes = 1 << 16;
  static constexpr std::size_t kMaxRowBytes = 1024;
  static constexpr std::size_t kSyncEveryBytes = 1 << 20;  // SyncAsItGrows' step

  CsvFile() = default;
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  ~CsvFile();

  /// Creates PATH.part (truncating), writes `header` and a newline. On
  /// failure the error names PATH.part and the reason.
  [[nodiscard]] Status Open(const std::string& path, const std::string& header);

  /// fdatasync every kSyncEveryBytes written, on the writing thread, so the
  /// fsync at Finish waits for the file's tail only (hil-sim: a run as fast
  /// as its engine). Off by default: a real-time recorder's writer must not
  /// block on the disk between its flushes, or a kill would cost more than
  /// kFlushEveryNs of rows. Call before Open.
  void SyncAsItGrows(bool on) { sync_as_it_grows_ = on; }

  /// Room for one row of at most kMaxRowBytes (newline included).
  [[nodiscard]] char* Row() {
    if (used_ + kMaxRowBytes > kBufferBytes) (void)Flush();
    return buffer_.get() + used_;
  }
  /// Commits the row that Row() returned, ending at `end` (newline included).
  void Commit(const char* end) {
    used_ = static_cast<std::size_t>(end - buffer_.get());
    ++rows_;
  }

  /// Writes every committed row out. False after a write error (kept: later
  /// rows are counted but not written).
  bool Flush();
  /// Flushes, closes and renames PATH.part to PATH. On failure the first
  /// error (naming the file); the .part file is then left in place, cut back
  /// to its last complete row.
  [[nodiscard]] Status Finish();

  [[nodiscard]] bool failed() const { return !error_.ok(); }
  [[nodiscard]] const Status& status() const { return error_; }
  [[nodiscard]] uint64_t rows() const { return rows_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  void Fail(const std::string& what, int err);

  int fd_ = -1;
  std::string path_, part_;
  Status error_;  // the first error; later ones are its consequences
  std::unique_ptr<char[]> buffer_;
  std::size_t used_ = 0;
  long long committed_bytes_ = 0;  // bytes of complete rows in the file
  long long synced_bytes_ = 0;     // of which fdatasync has returned
  bool sync_as_it_grows_ = false;
  uint64_t rows_ = 0;
};

/// Removes the files of `names` under `dir` (and their .part and .tmp),
/// so that a reused --out never shows an older run's file beside the new
/// ones. The first failure names DIR/NAME and the reason.
[[nodiscard]] Status ClearOutputs(const std::string& dir, const std::vector<std::string>& names);

/// Writes each row (formatted by Format::Append(row, out, end) -> end, the
/// newline included) to a CsvFile from a writer thread.
template <typename Row, typename Format>
class RowWriter {
  static_assert(std::is_trivially_copyable_v<Row> && std::is_trivially_default_constructible_v<Row>,
                "rows are copied into a ring allocated uninitialised and prefaulted by memset");

 public:
  static constexpr int64_t kFlushEveryNs = 50'000'000;  // rows at risk: at most ~50 ms
  static constexpr int64_t kPollNs = 5'000'000;         // the writer looks every 5 ms
  static constexpr long kWaitNs = 200'000;              // PushWaiting: retry every 0.2 ms
  static constexpr uint32_t kWakeEveryRows = 256;       // PushWaiting: wake the writer

  /// `capacity`: rows the ring holds (the rows the writer may lag behind).
  RowWriter(std::size_t capacity, Format format)
      : ring_(new Row[capacity + 1]), ring_size_(capacity + 1), format_(format) {
    sem_init(&wake_, 0, 0);
  }
  RowWriter(const RowWriter&) = delete;
  RowWriter& operator=(const RowWriter&) = delete;
  ~RowWriter() {
    (void)Finish();
    sem_destroy(&wake_);
  }

  /// CsvFile::SyncAsItGrows for this writer's file (before Start).
  void SyncAsItGrows(bool on) { file_.SyncAsItGrows(on); }

  /// Opens the file and starts the writer thread (SCHED_OTHER whatever the
  /// caller's policy: it must never compete with a SCHED_FIFO loop).
  [[nodiscard]] Status Start(const std::string& path, const std::string& header) {
    if (Status opened = file_.Open(path, header); !opened) return opened;
    // Prefault the ring (allocated uninitialised: touched once, here).
    std::memset(static_cast<void*>(ring_.get()), 0, sizeof(Row) * ring_size_);
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
    sched_param param{};
    param.sched_priority = 0;
    pthread_attr_setschedparam(&attr, &param);
    const int rc = pthread_create(&thread_, &attr, &RowWriter::Main, this);
    pthread_attr_destroy(&attr);
    if (rc != 0) {
      return Status::Fail(path, std::string("cannot start its writer thread: ") +
                                    std::strerror(rc));
    }
    running_ = true;
    return Status();
  }

  /// The loop's side: never blocks, never allocates. False (and counted) when
  /// the ring is full or the writer is not running.
  bool Push(const Row& r) noexcept {
    if (running_ && TryPush(r)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  /// A producer that may wait (hil-sim: no real-time loop): like Push, but
  /// when the ring is full it waits for the writer instead of dropping the
  /// row. False only when the writer is not running (counted as dropped).
  bool PushWaiting(const Row& r) noexcept {
    while (running_) {
      if (TryPush(r)) {
        // Wake the writer every kWakeEveryRows rather than let it find a
        // poll interval's rows at once: it keeps up as it goes, and Finish
        // waits for the formatting of at most that many rows.
        if (++unposted_ >= kWakeEveryRows) {
          unposted_ = 0;
          sem_post(&wake_);
        }
        return true;
      }
      sem_post(&wake_);  // full: the writer drains now, not at its next poll
      unposted_ = 0;
      timespec pause{0, kWaitNs};
      nanosleep(&pause, nullptr);
    }
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  /// Stops the writer after it has written every queued row, and finishes the
  /// file (renamed to its final name). The I/O error, if one occurred.
  /// Idempotent.
  [[nodiscard]] Status Finish() {
    if (running_) {
      stop_.store(true, std::memory_order_release);
      sem_post(&wake_);  // the writer drains now, not at its next poll
      pthread_join(thread_, nullptr);
      running_ = false;
      finish_status_ = file_.Finish();
    }
    return finish_status_;
  }

  [[nodiscard]] uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  /// Rows handed to the file (written, or lost to an I/O error: see failed()).
  [[nodiscard]] uint64_t rows() const { return rows_.load(std::memory_order_relaxed); }
  [[nodiscard]] bool failed() const { return failed_.load(std::memory_order_relaxed); }

 private:
  static void* Main(void* self) {
    static_cast<RowWriter*>(self)->Loop();
    return nullptr;
  }

  // Queues r unless the ring is full.
  bool TryPush(const Row& r) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t next = head + 1 == ring_size_ ? 0 : head + 1;
    if (next == tail_.load(std::memory_order_acquire)) return false;
    ring_[head] = r;
    head_.store(next, std::memory_order_release);
    return true;
  }

  static int64_t NowNs() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }

  // Sleeps kPollNs, or less when Finish posts the wake.
  void Pause() {
    timespec until{};
    clock_gettime(CLOCK_REALTIME, &until);  // sem_timedwait's clock
    until.tv_nsec += kPollNs;
    if (until.tv_nsec >= 1'000'000'000) {
      until.tv_nsec -= 1'000'000'000;
      ++until.tv_sec;
    }
    while (sem_timedwait(&wake_, &until) != 0 && errno == EINTR) {
    }
  }

  // Drains what the ring holds; true if it held anything.
  bool Drain() {
    std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t head = head_.load(std::memory_order_acquire);
    if (tail == head) return false;
    while (tail != head) {
      char* out = file_.Row();
      file_.Commit(format_.Append(ring_[tail], out, out + CsvFile::kMaxRowBytes));
      tail = tail + 1 == ring_size_ ? 0 : tail + 1;
      tail_.store(tail, std::memory_order_release);
      rows_.fetch_add(1, std::memory_order_relaxed);
    }
    return true;
  }

  void Loop() {
    int64_t last_flush = NowNs();
    bool pending = false;  // rows formatted but not yet written
    for (;;) {
      const bool stopping = stop_.load(std::memory_order_acquire);
      pending |= Drain();
      const int64_t now = NowNs();
      if (pending && now - last_flush >= kFlushEveryNs) {
        if (!file_.Flush()) failed_.store(true, std::memory_order_relaxed);
        last_flush = now;
        pending = false;
      }
      if (stopping) {
        Drain();
        return;  // Finish() flushes the rest
      }
      Pause();
    }
  }

  std::unique_ptr<Row[]> ring_;
  std::size_t ring_size_;
  Format format_;
  CsvFile file_;
  std::atomic<std::size_t> head_{0}, tail_{0};
  std::atomic<bool> stop_{false}, failed_{false};
  std::atomic<uint64_t> dropped_{0}, rows_{0};
  sem_t wake_;                // Finish, PushWaiting -> the writer's Pause
  uint32_t unposted_ = 0;     // PushWaiting's rows since its last wake
  pthread_t thread_{};
  bool running_ = false;
  Status finish_status_;  // Finish's result (success before it ran)
};

}  // namespace hil::host
