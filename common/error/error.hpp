// The one error shape of the host side (the scenario loader, the SocketCAN
// transport, output files, the processes): what the error is about (a file
// or a device), which key or option in it, and why. Errors are values: a
// function returns Result<T> (a value or an Error) or Status (nothing or an
// Error); nothing throws. HOST-ONLY (std::string); header-only so that
// common/config and common/host can both use it without linking each other.
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace hil::host {

struct Error {
  std::string file;    // the file or device the error is about; may be empty
  std::string key;     // dotted key or option inside it; may be empty
  std::string reason;  // what is wrong, and what to do when that is known

  /// "FILE: KEY: REASON", the empty parts left out.
  [[nodiscard]] std::string Message() const {
    std::string m;
    for (const std::string* part : {&file, &key}) {
      if (!part->empty()) m += *part + ": ";
    }
    return m + reason;
  }
};

/// A value, or the error that kept it from being made (E: Error or a type
/// derived from it). `value` is empty exactly when `error` says why.
template <typename T, typename E = Error>
struct Result {
  std::optional<T> value;
  E error;

  [[nodiscard]] static Result Ok(T v) { return Result{std::move(v), E{}}; }
  [[nodiscard]] static Result Fail(E e) { return Result{std::nullopt, std::move(e)}; }

  explicit operator bool() const { return value.has_value(); }
  [[nodiscard]] const T& operator*() const { return *value; }
  [[nodiscard]] T& operator*() { return *value; }
  [[nodiscard]] const T* operator->() const { return &*value; }
};

/// Success, or an Error: the result of a step that returns no value.
class [[nodiscard]] Status {
 public:
  Status() = default;                        // success
  Status(Error e) : error_(std::move(e)) {}  // NOLINT: an Error is a failed Status

  [[nodiscard]] static Status Fail(std::string file, std::string reason) {
    return Status(Error{std::move(file), "", std::move(reason)});
  }

  [[nodiscard]] bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  /// The error; only when !ok().
  [[nodiscard]] const Error& error() const { return *error_; }
  [[nodiscard]] std::string Message() const { return ok() ? std::string() : error_->Message(); }

 private:
  std::optional<Error> error_;
};

}  // namespace hil::host
