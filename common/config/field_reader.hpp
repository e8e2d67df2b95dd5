// Reading a config struct from a TOML table by walking its field list
// (common/model/fields.hpp): each member by its key, required or defaulted
// to the member's initial value, range-checked; enums by their name table;
// nested structs as sub-tables (or, inline, as keys of the same table);
// arrays of numbers and of tables. A field for one value of the struct's
// selector (its first enum member, e.g. shape = "linear_tanh") is read only
// for that value, and refused for the others. Errors go to the table's first
// error record (file, dotted key, reason), as every table reader's do.
//
// `Table` is the loader's table reader (Has, Node, Number, Fail, String,
// Numbers, Sub, Array, Entry, RejectUnknown). Host-only.
#pragma once

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "common/model/fields.hpp"

namespace hil::config {

/// `v` as the loader prints numbers.
inline std::string NumberText(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

/// "must be > 0", "must be in [lo, hi]", ...: the rule a value outside `r` breaks.
inline std::string RangeRule(const fields::Range& r) {
  if (r.bounded_below() && r.bounded_above()) {
    return std::string("must be in ") + (r.lo_open ? "(" : "[") + NumberText(r.lo) + ", " +
           NumberText(r.hi) + (r.hi_open ? ")" : "]");
  }
  if (r.bounded_below())
    return std::string("must be ") + (r.lo_open ? "> " : ">= ") + NumberText(r.lo);
  if (r.bounded_above())
    return std::string("must be ") + (r.hi_open ? "< " : "<= ") + NumberText(r.hi);
  return "must be finite";
}

/// `when` ("a" or "a, b") as the loader names selector values: "\"a\"" or
/// "\"a\", \"b\"".
inline std::string Quoted(const char* when) {
  std::string out = "\"";
  for (const char* c = when; *c != '\0'; ++c) {
    if (*c == ',') {
      out += "\", \"";
      while (c[1] == ' ') ++c;
    } else {
      out += *c;
    }
  }
  return out + "\"";
}

template <typename Table, typename T>
void ReadFields(Table& t, T& s);

template <typename Table>
class FieldReader {
 public:
  explicit FieldReader(Table& t) : t_(t) {}

  template <typename M>
  void operator()(const fields::Info& f, M& m) {
    if (f.presence == fields::Presence::kParent) return;
    if (!fields::Selects(f.when, selector_)) {
      if (t_.Has(f.key)) {
        t_.Fail(f.key, std::string("only meaningful for ") + (selector_key_ ? selector_key_ : "?") +
                           " = " + Quoted(f.when));
      }
      return;
    }
    Read(f, m);
  }

 private:
  template <typename M>
  void Read(const fields::Info& f, M& m) {
    if constexpr (std::is_enum_v<M>) {
      ReadEnum(f, m);
    } else if constexpr (fields::kHasFields<M>) {
      if (f.inline_keys) {
        ReadFields(t_, m);
      } else {
        Table sub = t_.Sub(f.key, f.required());
        if (!sub.present() && !f.required()) return;
        ReadFields(sub, m);
        sub.RejectUnknown();
      }
    } else if constexpr (fields::kIsArray<M> || fields::kIsVector<M>) {
      using E = std::remove_reference_t<decltype(fields::At(m, 0))>;
      if constexpr (fields::kHasFields<E>) {
        ReadTables(f, m);
      } else {
        ReadNumbers(f, m);
      }
    } else {
      ReadNumber(f, m);
    }
  }

  template <typename E>
  void ReadEnum(const fields::Info& f, E& m) {
    std::vector<std::string> allowed;
    for (const auto& n : fields::EnumTable<E>::kNames) allowed.emplace_back(n.key);
    const std::string fallback = f.required() ? "" : fields::KeyOf(m);
    const std::string v = t_.String(f.key, allowed, fallback);
    for (const auto& n : fields::EnumTable<E>::kNames) {
      if (v == n.key) {
        m = n.value;
        if (selector_ == nullptr) {
          selector_ = n.key;
          selector_key_ = f.key;
        }
      }
    }
  }

  template <typename M>
  void ReadNumber(const fields::Info& f, M& m) {
    // An optional key that is absent keeps the member's initial value as it is
    // (which may be a sentinel outside the range, e.g. spike_at_s = -1: none).
    if (!f.required() && !t_.Has(f.key)) return;
    const double v = t_.Number(f.key);
    if (f.integer) {
      if (v != std::floor(v) || !f.range.Contains(v)) {
        t_.Fail(f.key, "must be an integer in " + NumberText(f.range.lo) + ".." +
                           NumberText(f.range.hi) + " (got " + NumberText(v) + ")");
        return;
      }
      m = static_cast<M>(v);
      return;
    }
    if (!f.range.Contains(v)) t_.Fail(f.key, RangeRule(f.range) + " (got " + NumberText(v) + ")");
    m = static_cast<M>(v);
  }

  template <typename M>
  void ReadNumbers(const fields::Info& f, M& m) {
    constexpr std::size_t n = fields::SizeOf<M>();
    if (!f.required() && !t_.Has(f.key)) return;
    const std::vector<double> v = t_.Numbers(f.key, n);
    for (std::size_t j = 0; j < n; ++j) {
      if (!f.range.Contains(v[j])) {
        t_.Fail(f.key, "entries " + RangeRule(f.range));
        break;
      }
    }
    for (std::size_t j = 0; j < n; ++j) fields::At(m, j) = v[j];
  }

  template <typename M>
  void ReadTables(const fields::Info& f, M& m) {
    constexpr std::size_t n = fields::SizeOf<M>();
    if (!f.required() && !t_.Has(f.key)) return;
    const auto* a = t_.Array(f.key);
    const std::string count = std::to_string(n);
    if (!a) {
      t_.Fail(f.key, "missing (required): array of " + count + " tables");
    } else if (a->size() != n) {
      t_.Fail(f.key, "must have " + count + " entries");
    } else {
      for (std::size_t j = 0; j < n; ++j) {
        const std::string key = std::string(f.key) + "[" + std::to_string(j) + "]";
        const auto* e = a->get(j)->as_table();
        if (!e) t_.Fail(key, "must be a table");
        Table entry = t_.Entry(key, e);
        ReadFields(entry, fields::At(m, j));
        entry.RejectUnknown();
      }
    }
  }

  Table& t_;
  const char* selector_ = nullptr;      // the selector's value, as its TOML spelling
  const char* selector_key_ = nullptr;  // the selector's key
};

/// Every listed field of `s` from `t` (the caller rejects unknown keys once
/// it has read its own).
template <typename Table, typename T>
void ReadFields(Table& t, T& s) {
  FieldReader<Table> reader(t);
  T::Fields(reader, s);
}

}  // namespace hil::config
