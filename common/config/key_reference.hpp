// The scenario key reference (docs/scenario_keys.md), by walking the config
// structs' field lists (common/model/fields.hpp): one row per key with its
// unit, range, default (or "required") and doc line. Host-only.
#pragma once

#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "common/config/field_reader.hpp"
#include "common/model/fields.hpp"

namespace hil::config {

struct KeyRow {
  std::string key;      ///< dotted path; an array's entries as "name[]"
  std::string unit;     ///< "" when dimensionless
  std::string range;    ///< e.g. "> 0", "[0, 1]", "tanh, linear_tanh", "table"
  std::string initial;  ///< the default, or "required"
  std::string doc;
};

/// A range as the reference prints it.
inline std::string RangeText(const fields::Range& r, bool integer) {
  const std::string rule = RangeRule(r);
  if (integer) return "integer " + NumberText(r.lo) + ".." + NumberText(r.hi);
  if (rule == "must be finite") return "any";
  return rule.substr(std::strlen("must be "));
}

template <typename T>
void AppendKeys(std::vector<KeyRow>* rows, const std::string& table, const T& defaults);

namespace internal {

inline std::string Dotted(const std::string& table, const char* key) {
  return table.empty() ? std::string(key) : table + "." + key;
}

inline std::string Initial(const fields::Info& f, const std::string& value) {
  if (f.required()) return "required";
  return f.default_text ? f.default_text : value;
}

template <typename E>
std::string EnumChoices() {
  std::string out;
  for (const auto& n : fields::EnumTable<E>::kNames)
    out += (out.empty() ? "" : ", ") + std::string(n.key);
  return out;
}

template <typename M>
void AppendMemberKeys(std::vector<KeyRow>* rows, const std::string& table, const fields::Info& f,
                      const M& m) {
  const std::string key = Dotted(table, f.key);
  const std::string doc = f.when ? std::string(f.doc) + " (only when " + f.when + ")" : f.doc;
  if constexpr (fields::kHasFields<M>) {
    if (f.inline_keys) {
      AppendKeys(rows, table, m);
      return;
    }
    rows->push_back({key, "", "table", f.required() ? "required" : "optional", doc});
    AppendKeys(rows, key, m);
  } else if constexpr (fields::kIsArray<M> || fields::kIsVector<M>) {
    using E = std::remove_const_t<std::remove_reference_t<decltype(fields::At(m, 0))>>;
    const std::string n = std::to_string(fields::SizeOf<M>());
    if constexpr (fields::kHasFields<E>) {
      rows->push_back({key, "", "array of " + n + " tables", Initial(f, "optional"), doc});
      AppendKeys(rows, key + "[]", fields::At(m, 0));
    } else {
      std::string values;
      for (std::size_t j = 0; j < fields::SizeOf<M>(); ++j) {
        values += (j ? ", " : "") + NumberText(static_cast<double>(fields::At(m, j)));
      }
      rows->push_back({key, f.unit, n + " numbers, each " + RangeText(f.range, false),
                       Initial(f, "[" + values + "]"), doc});
    }
  } else if constexpr (std::is_enum_v<M>) {
    rows->push_back({key, "", EnumChoices<M>(), Initial(f, fields::KeyOf(m)), doc});
  } else {
    rows->push_back({key, f.unit, RangeText(f.range, f.integer),
                     Initial(f, NumberText(static_cast<double>(m))), doc});
  }
}

}  // namespace internal

/// One row per key of `T` in `table` (its fields' defaults from `defaults`);
/// members set from the enclosing table (fields::Presence::kParent) are that
/// table's rows.
template <typename T>
void AppendKeys(std::vector<KeyRow>* rows, const std::string& table, const T& defaults) {
  T::Fields(
      [&](const fields::Info& f, const auto& m) {
        if (f.presence != fields::Presence::kParent) internal::AppendMemberKeys(rows, table, f, m);
      },
      defaults);
}

/// Every key a scenario file may hold, table by table (scenario.cpp: the
/// structs the loader reads, walked the same way).
[[nodiscard]] std::vector<KeyRow> ScenarioKeys();

/// docs/scenario_keys.md: a title, how to read it, and KeyTable(ScenarioKeys()).
[[nodiscard]] std::string KeyReferenceDocument();

/// `text` for a Markdown table cell ('|' escaped).
inline std::string Cell(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    if (ch == '|') out += '\\';
    out += ch;
  }
  return out;
}

/// The rows as a Markdown table.
inline std::string KeyTable(const std::vector<KeyRow>& rows) {
  std::string out = "| key | unit | range | default | meaning |\n|---|---|---|---|---|\n";
  for (const KeyRow& r : rows) {
    out += "| `" + r.key + "` | " + Cell(r.unit) + " | " + Cell(r.range) + " | " + Cell(r.initial) +
           " | " + Cell(r.doc) + " |\n";
  }
  return out;
}

}  // namespace hil::config
