// The one TOML layer every spec reader stands on (scenario files, sweep
// specs, and any later format): reading a file's text, the character guard
// (toml_guard.hpp), the parse, and typed getters whose errors name the file,
// the key and the reason. Errors are values throughout: toml++ is used
// header-only with its exceptions off, so a syntax error comes back as a
// value, and the getters record the first error instead of throwing
// (hil_config compiles with -fno-exceptions, which proves it). Host-only.
#pragma once

#ifndef TOML_HEADER_ONLY
#define TOML_HEADER_ONLY 1
#endif
#ifndef TOML_EXCEPTIONS
#define TOML_EXCEPTIONS 0
#endif

#include <toml++/toml.h>

#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/config/config_error.hpp"

namespace hil::config {

// The first error of one load; every table reader of the file shares it.
// Only the first failure is kept (what follows it is often its consequence),
// and the readers go on with harmless defaults (0, an allowed string, an
// absent table) so that parsing runs to its end without ever dereferencing
// what it did not find; the loader then discards the half-filled value.
class FirstError {
 public:
  explicit FirstError(std::string file) : file_(std::move(file)) {}

  void Record(const std::string& key, const std::string& reason) {
    if (!error_) error_ = ConfigError{file_, key, reason};
  }
  void Record(const ConfigError& e) {
    if (!error_) error_ = e;
  }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] const std::optional<ConfigError>& error() const { return error_; }

 private:
  std::string file_;
  std::optional<ConfigError> error_;
};

// Reads one TOML table, remembering which keys were consumed so that unknown
// (misspelt) keys are reported instead of silently ignored. A null table
// reads as empty: an absent optional table, or one whose lookup failed.
// Every getter marks its key consumed; a getter with a fallback returns it
// when the key is absent; on an error each returns a harmless default.
class Table {
 public:
  Table(FirstError* errors, std::string prefix, const toml::table* t)
      : errors_(errors), prefix_(std::move(prefix)), t_(t) {}

  [[nodiscard]] bool present() const { return t_ != nullptr; }
  /// No error recorded yet in this file (by any table of it).
  [[nodiscard]] bool ok() const { return !errors_->error(); }

  /// The dotted key of `k` in this table ("controller.spsd.k1").
  [[nodiscard]] std::string Key(const std::string& k) const {
    return prefix_.empty() ? k : prefix_ + "." + k;
  }

  [[nodiscard]] const std::string& file() const { return errors_->file(); }
  void Record(const ConfigError& e) const { errors_->Record(e); }

  /// Records the error (if it is the first); the caller carries on with a default.
  void Fail(const std::string& k, const std::string& reason) const {
    errors_->Record(Key(k), reason);
  }

  [[nodiscard]] bool Has(const std::string& k) const { return t_ && t_->contains(k); }
  /// The node at `k` (null if absent), marked consumed.
  const toml::node* Node(const std::string& k);

  /// A finite number (an integer or a float): required, or the fallback.
  double Number(const std::string& k);
  double Number(const std::string& k, double fallback);
  /// A number in [lo, hi] (a physically meaningful range; lo > 0 excludes 0).
  double InRange(const std::string& k, double lo, double hi);
  double InRange(const std::string& k, double lo, double hi, double fallback);
  double Positive(const std::string& k);
  double Positive(const std::string& k, double fallback);
  double NonNegative(const std::string& k);
  double NonNegative(const std::string& k, double fallback);
  /// A whole number in [lo, hi] (lo on error).
  double Whole(const std::string& k, double lo, double hi);

  /// One of `allowed`; on error the fallback, else the first allowed value.
  /// An empty fallback makes the key required.
  std::string String(const std::string& k, const std::vector<std::string>& allowed,
                     const std::string& fallback = "");
  /// Any string (required); "" on error.
  std::string Text(const std::string& k);

  /// Exactly `size` numbers (zeros on error).
  std::vector<double> Numbers(const std::string& k, std::size_t size);
  /// A non-empty array of finite numbers (empty on error).
  std::vector<double> NumberList(const std::string& k);
  /// A non-empty array of strings, each one of `allowed` (any string if
  /// `allowed` is empty; `what` names them in the error); empty on error.
  std::vector<std::string> StringList(const std::string& k, const std::vector<std::string>& allowed,
                                      const std::string& what = "");

  /// The table at `k`; on error (or if absent) a null table, which reads as empty.
  Table Sub(const std::string& k, bool required);
  /// A table of the same file below this one (an array entry, key "k").
  [[nodiscard]] Table Entry(const std::string& k, const toml::table* t) const {
    return Table(errors_, Key(k), t);
  }
  /// The array at `k`; null if absent or on error.
  const toml::array* Array(const std::string& k);
  /// The tables of the array at `k` ("k[i]"); a non-table entry is an error.
  std::vector<Table> Tables(const std::string& k);

  /// Every key of the table, in the file's order (none are marked consumed).
  [[nodiscard]] std::vector<std::string> Keys() const;

  /// Call when done with a table: any key not consumed is an error.
  void RejectUnknown() const;
  /// Any key of this table not in `known` is an error now (before reading it).
  void RejectUnknown(const std::vector<std::string>& known) const;

  /// A number as errors print it (std::ostream's default, 6 digits).
  static std::string Str(double v);

 private:
  // A finite number (0 on error).
  double AsNumber(const std::string& k, const toml::node& n) const;
  // The array at `k`, required and non-empty ("an array of `of`"); null on error.
  const toml::array* NonEmptyArray(const std::string& k, const std::string& of);

  FirstError* errors_;
  std::string prefix_;
  const toml::table* t_;
  std::set<std::string> used_;
};

/// The text of the file at `path`, or why there is none to parse (no such
/// file, a directory: "is a directory, not a `what`", a device, unreadable).
/// An empty file is returned as "" (ParseText refuses it).
std::optional<std::string> ReadSpecText(const std::string& path, const std::string& what,
                                        ConfigError* error);

/// `text` parsed as the TOML file `file` (the name every error carries): an
/// empty text, a character the guard refuses, a syntax error ("TOML syntax
/// error at line L, column C: ...") or a table with no key is an error.
Loaded<toml::table> ParseText(const std::string& text, const std::string& file);

/// Parses `text` and calls fill(root, value) on its root table; the value if
/// no getter recorded an error, else the first error.
template <typename T, typename Fill>
Loaded<T> ReadText(const std::string& text, const std::string& file, Fill fill) {
  Loaded<T> out;
  Loaded<toml::table> parsed = ParseText(text, file);
  if (!parsed) {
    out.error = parsed.error;
    return out;
  }
  FirstError errors(file);
  T value{};
  Table root(&errors, "", &*parsed.value);
  fill(root, value);
  if (errors.error()) {
    out.error = *errors.error();
  } else {
    out.value = std::move(value);
  }
  return out;
}

/// ReadSpecText, then ReadText.
template <typename T, typename Fill>
Loaded<T> ReadFile(const std::string& path, const std::string& what, Fill fill) {
  Loaded<T> out;
  const std::optional<std::string> text = ReadSpecText(path, what, &out.error);
  if (!text) return out;
  return ReadText<T>(*text, path, fill);
}

}  // namespace hil::config
