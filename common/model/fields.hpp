// The one list of a config struct's fields. Every config struct that a
// scenario sets has a static member
//
//   template <typename V, typename... Self>
//   static constexpr void Fields(V&& v, Self&... s) {
//     v(fields::Required("k1", "1/rad", fields::Range::Positive(), "doc"), s.k1...);
//     ...
//   }
//
// calling the visitor once per member with its description (fields::Info:
// name, TOML key, unit, range, required or its default, one doc line) and
// that member of each struct passed (none, one, or two for a copy). The TOML
// reader, the scalar cast, the MCU header writer, the JSON writer and the key
// reference all walk this list, so a member is spelled once. Rules between
// fields (a knee only for one shape, φ̂(0) within its bound) are explicit
// checks next to the list, in the loader.
//
// Enums get one name table each (EnumTable<E>): the TOML spelling and the C++
// enumerator, used by ToString, the reader and the header writer.
//
// MCU-safe: constexpr, const char*, no heap; the structs are compiled into the
// STM32 images (only Cast walks the list there).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>

#include "common/math/scalar_math.hpp"

namespace hil::fields {

/// Where a value may lie: from lo to hi, each end closed or open (an infinite
/// end is open). Values are finite in any case.
struct Range {
  double lo;
  double hi;
  bool lo_open;
  bool hi_open;

  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr Range Any() { return {-kInf, kInf, true, true}; }
  static constexpr Range Positive() { return {0.0, kInf, true, true}; }
  static constexpr Range NonNegative() { return {0.0, kInf, false, true}; }
  static constexpr Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static constexpr Range Open(double lo, double hi) { return {lo, hi, true, true}; }
  /// (lo, hi]
  static constexpr Range AboveUpTo(double lo, double hi) { return {lo, hi, true, false}; }

  [[nodiscard]] constexpr bool Contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  [[nodiscard]] constexpr bool bounded_above() const { return hi < kInf; }
  [[nodiscard]] constexpr bool bounded_below() const { return lo > -kInf; }
};

enum class Presence : uint8_t {
  kRequired,  ///< the key must be given
  kOptional,  ///< absent: the member keeps its initial value (the struct's default)
  kParent,    ///< set from a key of the enclosing table (read there, not in this table)
};

/// One member: how it is named, read, checked and documented.
struct Info {
  const char* name;  ///< the C++ member
  const char* key;   ///< its TOML key (usually the name)
  const char* unit;  ///< "" when dimensionless
  Range range;       ///< for numbers (each entry of an array)
  Presence presence;
  const char* doc;                     ///< one line
  const char* when = nullptr;          ///< read only when the table's selector has this value
                                       ///< (or one of a list "a, b, c": Selects)
  const char* default_text = nullptr;  ///< a default that depends on other fields
  bool inline_keys = false;            ///< a nested struct whose keys are in this table
  bool integer = false;                ///< a whole number

  [[nodiscard]] constexpr Info Key(const char* k) const {
    Info i = *this;
    i.key = k;
    return i;
  }
  [[nodiscard]] constexpr Info When(const char* selector) const {
    Info i = *this;
    i.when = selector;
    return i;
  }
  [[nodiscard]] constexpr Info DefaultText(const char* text) const {
    Info i = *this;
    i.default_text = text;
    return i;
  }
  [[nodiscard]] constexpr Info Inline() const {
    Info i = *this;
    i.inline_keys = true;
    return i;
  }
  [[nodiscard]] constexpr Info Integer() const {
    Info i = *this;
    i.integer = true;
    return i;
  }
  [[nodiscard]] constexpr bool required() const { return presence == Presence::kRequired; }
};

[[nodiscard]] constexpr Info Required(const char* name, const char* unit, Range range,
                                      const char* doc) {
  return Info{name, name, unit, range, Presence::kRequired, doc};
}
[[nodiscard]] constexpr Info Optional(const char* name, const char* unit, Range range,
                                      const char* doc) {
  return Info{name, name, unit, range, Presence::kOptional, doc};
}
/// A member the enclosing table's key `parent_key` sets (e.g. β, shared by the laws).
[[nodiscard]] constexpr Info FromParent(const char* name, const char* parent_key, const char* unit,
                                        const char* doc) {
  return Info{name, parent_key, unit, Range::Any(), Presence::kParent, doc};
}

/// Whether a field's `when` ("a" or a list "a, b, c") names `selector` (a
/// field without `when` is for every selector value; none set: only those).
[[nodiscard]] constexpr bool Selects(const char* when, const char* selector) {
  if (when == nullptr) return true;
  if (selector == nullptr) return false;
  const char* w = when;
  while (*w != '\0') {
    const char* s = selector;
    while (*s != '\0' && *w == *s) {
      ++w;
      ++s;
    }
    if (*s == '\0' && (*w == '\0' || *w == ',')) return true;
    while (*w != '\0' && *w != ',') ++w;  // the rest of this entry
    while (*w == ',' || *w == ' ') ++w;
  }
  return false;
}

/// One enumerator: its TOML spelling and its C++ name.
template <typename E>
struct EnumName {
  E value;
  const char* key;  ///< e.g. "linear_tanh"
  const char* cpp;  ///< e.g. "kLinearTanh"
};

/// Specialised next to each enum: `static constexpr const char* kType` (the
/// qualified C++ type below hil::, e.g. "control::SaturationShape") and
/// `static constexpr EnumName<E> kNames[]`.
template <typename E>
struct EnumTable;

template <typename E>
[[nodiscard]] constexpr const EnumName<E>* FindEnum(E value) {
  for (const auto& n : EnumTable<E>::kNames) {
    if (n.value == value) return &n;
  }
  return nullptr;
}

/// The TOML spelling of `value` ("?" if it has none).
template <typename E>
[[nodiscard]] constexpr const char* KeyOf(E value) {
  const EnumName<E>* n = FindEnum(value);
  return n ? n->key : "?";
}

/// The C++ enumerator of `value` ("?" if it has none).
template <typename E>
[[nodiscard]] constexpr const char* CppOf(E value) {
  const EnumName<E>* n = FindEnum(value);
  return n ? n->cpp : "?";
}

namespace internal {

// Accepts any call: used to detect a Fields() member.
struct AnyVisitor {
  template <typename... A>
  constexpr void operator()(const Info&, A&...) const {}
};

template <typename T, typename = void>
struct HasFields : std::false_type {};
template <typename T>
struct HasFields<T,
                 std::void_t<decltype(T::Fields(std::declval<AnyVisitor&>(), std::declval<T&>()))>>
    : std::true_type {};

template <typename T>
struct IsStdArray : std::false_type {};
template <typename T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};

// An Eigen fixed-size column vector (Vec4): RowsAtCompileTime entries, v(j).
template <typename T, typename = void>
struct IsEigenVector : std::false_type {};
template <typename T>
struct IsEigenVector<T, std::void_t<decltype(T::RowsAtCompileTime)>>
    : std::bool_constant<(T::RowsAtCompileTime > 0)> {};

}  // namespace internal

/// A struct with a field list.
template <typename T>
inline constexpr bool kHasFields = internal::HasFields<std::remove_const_t<T>>::value;
/// A std::array member (an array of numbers or of tables).
template <typename T>
inline constexpr bool kIsArray = internal::IsStdArray<std::remove_const_t<T>>::value;
/// An Eigen fixed-size vector member (an array of numbers).
template <typename T>
inline constexpr bool kIsVector = internal::IsEigenVector<std::remove_const_t<T>>::value;

/// Entries of an array or vector member.
template <typename T>
[[nodiscard]] constexpr std::size_t SizeOf() {
  using U = std::remove_const_t<T>;
  if constexpr (kIsArray<U>) {
    return std::tuple_size<U>::value;
  } else {
    return static_cast<std::size_t>(U::RowsAtCompileTime);
  }
}

/// Entry j of an array or vector member.
template <typename T>
[[nodiscard]] constexpr auto& At(T& v, std::size_t j) {
  if constexpr (kIsArray<std::remove_const_t<T>>) {
    return v[j];
  } else {
    return v(static_cast<int>(j));
  }
}

template <typename D, typename S>
constexpr void CastValue(D& d, const S& s);

struct CastVisitor {
  template <typename D, typename S>
  constexpr void operator()(const Info&, D& d, const S& s) const {
    CastValue(d, s);
  }
};

/// d = s in d's scalar (math::FromDouble of math::ToDouble), member by member.
template <typename D, typename S>
constexpr void CastValue(D& d, const S& s) {
  if constexpr (std::is_enum_v<D>) {
    d = s;
  } else if constexpr (kHasFields<D>) {
    D::Fields(CastVisitor{}, d, s);
  } else if constexpr (kIsArray<D> || kIsVector<D>) {
    for (std::size_t j = 0; j < SizeOf<D>(); ++j) CastValue(At(d, j), At(s, j));
  } else {
    d = math::FromDouble<D>(math::ToDouble(s));
  }
}

/// `s` in scalar To: every listed member converted (To a struct of the same
/// template in another scalar).
template <typename To, typename From>
[[nodiscard]] constexpr To CastFields(const From& s) {
  To d{};
  From::Fields(CastVisitor{}, d, s);
  return d;
}

}  // namespace hil::fields
