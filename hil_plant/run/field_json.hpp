// A config struct as JSON, by walking its field list (common/model/fields.hpp):
// an object of its members by name, nested structs as objects, arrays and
// vectors as arrays, enums by their TOML spelling. Host-only.
#pragma once

#include <type_traits>

#include "common/host/output_files.hpp"
#include "common/model/fields.hpp"

namespace hil::plant {

template <typename T>
host::Json FieldsJson(const T& s);

/// One member as JSON.
template <typename M>
host::Json MemberJson(const M& m) {
  if constexpr (std::is_enum_v<M>) {
    return fields::KeyOf(m);
  } else if constexpr (fields::kHasFields<M>) {
    return FieldsJson(m);
  } else if constexpr (fields::kIsArray<M> || fields::kIsVector<M>) {
    host::Json a = host::Json::array();
    for (std::size_t j = 0; j < fields::SizeOf<M>(); ++j) a.push_back(MemberJson(fields::At(m, j)));
    return a;
  } else if constexpr (std::is_integral_v<M>) {
    return m;
  } else {
    return host::NumberOrNull(static_cast<double>(m));
  }
}

/// Every listed member of `s`, by name.
template <typename T>
host::Json FieldsJson(const T& s) {
  host::Json j = host::Json::object();
  T::Fields([&j](const fields::Info& f, const auto& m) { j[f.name] = MemberJson(m); }, s);
  return j;
}

}  // namespace hil::plant
