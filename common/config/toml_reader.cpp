// The TOML layer (toml_reader.hpp): the getters, the text, the parse.
#include "common/config/toml_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "common/config/toml_guard.hpp"

namespace hil::config {

std::string ConfigError::Message() const {
  std::ostringstream o;
  o << file << ": ";
  if (!key.empty()) o << key << ": ";
  o << reason;
  return o.str();
}

const toml::node* Table::Node(const std::string& k) {
  used_.insert(k);
  return t_ ? t_->get(k) : nullptr;
}

double Table::Number(const std::string& k) {
  const toml::node* n = Node(k);
  if (!n) {
    Fail(k, "missing (required)");
    return 0.0;
  }
  return AsNumber(k, *n);
}

double Table::Number(const std::string& k, double fallback) {
  return Has(k) ? Number(k) : (used_.insert(k), fallback);
}

double Table::InRange(const std::string& k, double lo, double hi) {
  const double v = Number(k);
  if (!(v >= lo && v <= hi)) {
    Fail(k, "must be in [" + Str(lo) + ", " + Str(hi) + "] (got " + Str(v) + ")");
  }
  return v;
}

double Table::InRange(const std::string& k, double lo, double hi, double fallback) {
  return Has(k) ? InRange(k, lo, hi) : (used_.insert(k), fallback);
}

double Table::Positive(const std::string& k) {
  const double v = Number(k);
  if (!(v > 0.0)) Fail(k, "must be > 0 (got " + Str(v) + ")");
  return v;
}

double Table::Positive(const std::string& k, double fallback) {
  return Has(k) ? Positive(k) : (used_.insert(k), fallback);
}

double Table::NonNegative(const std::string& k) {
  const double v = Number(k);
  if (!(v >= 0.0)) Fail(k, "must be >= 0 (got " + Str(v) + ")");
  return v;
}

double Table::NonNegative(const std::string& k, double fallback) {
  return Has(k) ? NonNegative(k) : (used_.insert(k), fallback);
}

double Table::Whole(const std::string& k, double lo, double hi) {
  const bool had = Has(k);
  const double v = Number(k);
  if (had && (v != std::floor(v) || !(v >= lo && v <= hi))) {
    Fail(k, "must be a whole number in [" + Str(lo) + ", " + Str(hi) + "] (got " + Str(v) + ")");
    return lo;
  }
  return v;
}

std::string Table::String(const std::string& k, const std::vector<std::string>& allowed,
                          const std::string& fallback) {
  const std::string harmless = fallback.empty() ? allowed.front() : fallback;
  const toml::node* n = Node(k);
  if (!n) {
    if (fallback.empty()) Fail(k, "missing (required)");
    return harmless;
  }
  const auto s = n->value<std::string>();
  if (!s) {
    Fail(k, "must be a string");
    return harmless;
  }
  for (const auto& a : allowed) {
    if (*s == a) return *s;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  Fail(k, "unknown value \"" + *s + "\" (expected one of: " + list + ")");
  return harmless;
}

std::string Table::Text(const std::string& k) {
  const toml::node* n = Node(k);
  if (!n) {
    Fail(k, "missing (required)");
    return "";
  }
  const auto s = n->value_exact<std::string>();
  if (!s) Fail(k, "must be a string");
  return s.value_or("");
}

std::vector<double> Table::Numbers(const std::string& k, std::size_t size) {
  std::vector<double> out(size, 0.0);
  const toml::node* n = Node(k);
  if (!n) {
    Fail(k, "missing (required)");
    return out;
  }
  const toml::array* a = n->as_array();
  if (!a) {
    Fail(k, "must be an array of " + std::to_string(size) + " numbers");
    return out;
  }
  if (a->size() != size) {
    Fail(k,
         "must have " + std::to_string(size) + " entries (got " + std::to_string(a->size()) + ")");
    return out;
  }
  for (std::size_t i = 0; i < size; ++i) {
    out[i] = AsNumber(k + "[" + std::to_string(i) + "]", *a->get(i));
  }
  return out;
}

const toml::array* Table::NonEmptyArray(const std::string& k, const std::string& of) {
  const toml::array* a = Array(k);
  if (!a) {
    if (!Has(k)) Fail(k, "missing (required): an array of " + of);
    return nullptr;
  }
  if (a->empty()) {
    Fail(k, "empty: give at least one value");
    return nullptr;
  }
  return a;
}

std::vector<double> Table::NumberList(const std::string& k) {
  const toml::array* a = NonEmptyArray(k, "numbers");
  if (!a) return {};
  std::vector<double> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    const auto d = e.value_exact<double>();
    const auto n = e.value_exact<int64_t>();
    const double v = d ? *d : n ? static_cast<double>(*n) : std::nan("");
    if (!std::isfinite(v)) {
      Fail(k + "[" + std::to_string(i) + "]", "must be a finite number");
      return {};
    }
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> Table::StringList(const std::string& k,
                                           const std::vector<std::string>& allowed,
                                           const std::string& what) {
  const toml::array* a = NonEmptyArray(k, "strings");
  if (!a) return {};
  std::string list;
  for (const auto& s : allowed) list += (list.empty() ? "\"" : ", \"") + s + "\"";
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto s = a->get(i)->value_exact<std::string>();
    const bool known =
        s && (allowed.empty() || std::find(allowed.begin(), allowed.end(), *s) != allowed.end());
    if (!known) {
      Fail(k + "[" + std::to_string(i) + "]", allowed.empty() ? "must be a string"
                                              : what.empty()
                                                  ? "must be one of " + list
                                                  : "must be " + what + " (" + list + ")");
      return {};
    }
    out.push_back(*s);
  }
  return out;
}

Table Table::Sub(const std::string& k, bool required) {
  const toml::node* n = Node(k);
  if (!n) {
    if (required) Fail(k, "missing table (required)");
    return Table(errors_, Key(k), nullptr);
  }
  const toml::table* t = n->as_table();
  if (!t) Fail(k, "must be a table");
  return Table(errors_, Key(k), t);
}

const toml::array* Table::Array(const std::string& k) {
  const toml::node* n = Node(k);
  if (!n) return nullptr;
  const toml::array* a = n->as_array();
  if (!a) Fail(k, "must be an array");
  return a;
}

std::vector<Table> Table::Tables(const std::string& k) {
  std::vector<Table> out;
  const toml::array* a = Array(k);
  for (std::size_t i = 0; a && i < a->size(); ++i) {
    const std::string key = k + "[" + std::to_string(i) + "]";
    const toml::table* e = a->get(i)->as_table();
    if (!e) {
      Fail(key, "must be a table");
      return {};
    }
    out.push_back(Entry(key, e));
  }
  return out;
}

std::vector<std::string> Table::Keys() const {
  std::vector<std::string> keys;
  if (!t_) return keys;
  for (const auto& [key, node] : *t_) keys.emplace_back(key.str());
  return keys;
}

void Table::RejectUnknown() const {
  if (!t_) return;
  for (const auto& [key, node] : *t_) {
    const std::string k(key.str());
    if (!used_.count(k)) {
      Fail(k, "unknown key");
      return;
    }
  }
}

void Table::RejectUnknown(const std::vector<std::string>& known) const {
  if (!t_) return;
  for (const auto& [key, node] : *t_) {
    const std::string k(key.str());
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      Fail(k, "unknown key");
      return;
    }
  }
}

std::string Table::Str(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

double Table::AsNumber(const std::string& k, const toml::node& n) const {
  if (auto d = n.value_exact<double>()) {
    if (std::isfinite(*d)) return *d;
    Fail(k, "must be finite");
    return 0.0;
  }
  if (auto i = n.value_exact<int64_t>()) return static_cast<double>(*i);
  Fail(k, "must be a number");
  return 0.0;
}

std::optional<std::string> ReadSpecText(const std::string& path, const std::string& what,
                                        ConfigError* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) {
    *error = {path, "", "no such file"};
    return std::nullopt;
  }
  if (ec) {
    *error = {path, "", "cannot be read: " + ec.message()};
    return std::nullopt;
  }
  if (fs::is_directory(status)) {
    *error = {path, "", "is a directory, not a " + what};
    return std::nullopt;
  }
  if (fs::is_character_file(status) || fs::is_block_file(status)) {
    *error = {path, "", "is a device, not a " + what};  // /dev/zero would never end
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = {path, "", std::string("cannot be read: ") + std::strerror(errno)};
    return std::nullopt;
  }
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) {
    *error = {path, "", std::string("cannot be read: ") + std::strerror(errno)};
    return std::nullopt;
  }
  return text;
}

namespace {

void UnshieldNode(toml::node& n);

// Every key and string of `t` as the user wrote it (toml_guard.hpp, Shield).
void UnshieldTable(toml::table& t) {
  std::vector<std::string> renamed;
  for (auto&& [key, node] : t) {
    UnshieldNode(node);
    const std::string k(key.str());
    if (Unshield(k) != k) renamed.push_back(k);
  }
  for (const std::string& k : renamed) {
    t.get(k)->visit([&](auto&& n) { t.insert_or_assign(Unshield(k), std::move(n)); });
    t.erase(k);
  }
}

void UnshieldNode(toml::node& n) {
  if (toml::table* t = n.as_table()) {
    UnshieldTable(*t);
  } else if (toml::array* a = n.as_array()) {
    for (toml::node& e : *a) UnshieldNode(e);
  } else if (toml::value<std::string>* s = n.as_string()) {
    s->get() = Unshield(s->get());
  }
}

}  // namespace

Loaded<toml::table> ParseText(const std::string& text, const std::string& file) {
  Loaded<toml::table> out;
  if (text.empty()) {
    out.error = {file, "", "the file is empty"};
    return out;
  }
  if (const std::string bad = BadCharacter(text); !bad.empty()) {
    out.error = {file, "", bad};
    return out;
  }
  toml::parse_result parsed = toml::parse(Shield(text), file);
  if (!parsed) {
    const auto& err = parsed.error();
    std::ostringstream reason;
    reason << "TOML syntax error at line " << err.source().begin.line << ", column "
           << err.source().begin.column << ": " << err.description();
    out.error = {file, "", Unshield(reason.str())};
    return out;
  }
  if (parsed.table().empty()) {
    out.error = {file, "", "the file is empty (only comments or white space)"};
    return out;
  }
  out.value = std::move(parsed.table());
  UnshieldTable(*out.value);
  return out;
}

}  // namespace hil::config
