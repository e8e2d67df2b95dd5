// The MCU header's assignments of a config struct, written by walking its
// field list (common/model/fields.hpp): "  c.PREFIX.NAME = VALUE;" for every
// member (those of another selector value aside), nested structs and arrays
// member by member, enums by their C++ enumerator from the enum's name table. Doubles are printed so that they
// read back bit for bit. Host-only.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>

#include "common/model/fields.hpp"

namespace hil::mcu_header {

/// The shortest "%.Ng" (N = 15..17) that reads back as the same double, as a
/// C++ floating literal ("75.0", not "75"). The loader admits finite numbers
/// only, so there is no inf or NaN to spell.
inline std::string Num(double v) {
  char buf[40];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;  // "%g" keeps the sign of a zero
  }
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

/// `value` as a C++ expression of its member type.
template <typename M>
std::string ValueText(const M& value) {
  if constexpr (std::is_enum_v<M>) {
    return std::string(fields::EnumTable<M>::kType) + "::" + fields::CppOf(value);
  } else if constexpr (std::is_integral_v<M>) {
    return std::to_string(value);
  } else {
    return Num(static_cast<double>(value));
  }
}

template <typename T>
void AppendAssignments(std::string* out, const std::string& prefix, const T& s);

/// Appends the assignment lines of one member `path` (e.g. "spsd.k1").
template <typename M>
void AppendMember(std::string* out, const std::string& path, const M& m) {
  if constexpr (fields::kHasFields<M>) {
    AppendAssignments(out, path, m);
  } else if constexpr (fields::kIsArray<M>) {
    for (std::size_t j = 0; j < fields::SizeOf<M>(); ++j) {
      AppendMember(out, path + "[" + std::to_string(j) + "]", fields::At(m, j));
    }
  } else if constexpr (fields::kIsVector<M>) {
    for (std::size_t j = 0; j < fields::SizeOf<M>(); ++j) {
      AppendMember(out, path + "(" + std::to_string(j) + ")", fields::At(m, j));
    }
  } else {
    *out += "  c." + path + " = " + ValueText(m) + ";\n";
  }
}

/// Appends "  c.PREFIX.NAME = VALUE;" for every listed member of `s` (no
/// prefix: "  c.NAME = VALUE;"). A member for one value of the struct's
/// selector (its first enum member) only for that value: otherwise it keeps
/// its default, as in the loader, which did not read it.
template <typename T>
void AppendAssignments(std::string* out, const std::string& prefix, const T& s) {
  const char* selector = nullptr;
  T::Fields(
      [&](const fields::Info& f, const auto& m) {
        using M = std::remove_const_t<std::remove_reference_t<decltype(m)>>;
        if constexpr (std::is_enum_v<M>) {
          if (selector == nullptr) selector = fields::KeyOf(m);
        }
        if (!fields::Selects(f.when, selector)) return;
        AppendMember(out, prefix.empty() ? std::string(f.name) : prefix + "." + f.name, m);
      },
      s);
}

}  // namespace hil::mcu_header
