#include "common/host/csv_stream.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace hil::host {

CsvFile::~CsvFile() {
  if (fd_ >= 0) ::close(fd_);  // a Finish() never called: PATH.part stays
}

void CsvFile::Fail(const std::string& what, int err) {
  if (error_.ok()) error_ = Status::Fail(what, std::strerror(err));
}

Status CsvFile::Open(const std::string& path, const std::string& header) {
  path_ = path;
  part_ = path + ".part";
  buffer_.reset(new char[kBufferBytes]);
  std::memset(buffer_.get(), 0, kBufferBytes);  // prefault
  fd_ = ::open(part_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return Status::Fail(part_, std::strerror(errno));
  std::memcpy(buffer_.get(), header.data(), header.size());
  buffer_[header.size()] = '\n';
  used_ = header.size() + 1;
  (void)Flush();
  return error_;
}

bool CsvFile::Flush() {
  if (!error_.ok() || fd_ < 0) {
    used_ = 0;  // after an error rows are counted, not written
    return false;
  }
  std::size_t done = 0;
  while (done < used_) {
    const ssize_t n = ::write(fd_, buffer_.get() + done, used_ - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      Fail(part_, n < 0 ? errno : ENOSPC);
      // Cut the file back to its last complete row: never half a row.
      if (::ftruncate(fd_, static_cast<off_t>(committed_bytes_)) != 0) Fail(part_, errno);
      used_ = 0;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  committed_bytes_ += static_cast<long long>(used_);
  used_ = 0;
  // Durable as it grows (SyncAsItGrows): Finish's fsync then has the last
  // kSyncEveryBytes at most to wait for, instead of the whole file at the
  // end of the run. (EINVAL: a file that cannot be synced, such as a pipe,
  // is left as it is.)
  if (sync_as_it_grows_ &&
      committed_bytes_ - synced_bytes_ >= static_cast<long long>(kSyncEveryBytes)) {
    if (::fdatasync(fd_) != 0 && errno != EINVAL) {
      Fail(part_, errno);
      return false;
    }
    synced_bytes_ = committed_bytes_;
  }
  return true;
}

Status CsvFile::Finish() {
  if (fd_ < 0) return error_;
  bool ok = Flush();
  if (ok && ::fsync(fd_) != 0 && errno != EINVAL) {
    Fail(part_, errno);
    ok = false;
  }
  if (::close(fd_) != 0 && ok) {
    Fail(part_, errno);
    ok = false;
  }
  fd_ = -1;
  if (ok && std::rename(part_.c_str(), path_.c_str()) != 0) {
    Fail(path_, errno);
    ok = false;
  }
  return error_;
}

Status ClearOutputs(const std::string& dir, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    for (const char* suffix : {"", ".part", ".tmp"}) {
      const std::string p = dir + "/" + name + suffix;
      if (::unlink(p.c_str()) != 0 && errno != ENOENT) {
        return Status::Fail(p, std::string("cannot remove the previous run's file: ") +
                                   std::strerror(errno));
      }
    }
  }
  return Status();
}

}  // namespace hil::host
