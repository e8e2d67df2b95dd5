// The TOML writer (toml_writer.hpp).
#include "common/config/toml_writer.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string_view>

namespace hil::config {
namespace {

void WriteTomlValue(std::ostream& out, const toml::node& n);

void WriteTomlKey(std::ostream& out, std::string_view key) {
  const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  if (bare) {
    out << key;
    return;
  }
  WriteTomlValue(out, toml::value<std::string>(std::string(key)));
}

void WriteTomlString(std::ostream& out, const std::string& v) {
  out << '"';
  for (const char c : v) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out << '\\' << c;
    } else if (u < 0x20 || u == 0x7f) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", u);
      out << esc;
    } else {
      out << c;
    }
  }
  out << '"';
}

void WriteTomlFloat(std::ostream& out, double v) {
  if (std::isnan(v)) {
    out << "nan";
    return;
  }
  if (std::isinf(v)) {
    out << (v < 0 ? "-inf" : "inf");
    return;
  }
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  const std::string_view text(buf, static_cast<std::size_t>(r.ptr - buf));
  out << text;
  if (text.find_first_of(".eE") == std::string_view::npos) out << ".0";
}

void WriteTomlValue(std::ostream& out, const toml::node& n) {
  if (const auto* t = n.as_table()) {
    out << '{';
    bool first = true;
    for (const auto& [k, v] : *t) {
      out << (first ? " " : ", ");
      first = false;
      WriteTomlKey(out, k.str());
      out << " = ";
      WriteTomlValue(out, v);
    }
    out << (first ? "}" : " }");
  } else if (const auto* a = n.as_array()) {
    out << '[';
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (i) out << ", ";
      WriteTomlValue(out, *a->get(i));
    }
    out << ']';
  } else if (const auto* s = n.as_string()) {
    WriteTomlString(out, s->get());
  } else if (const auto* f = n.as_floating_point()) {
    WriteTomlFloat(out, f->get());
  } else if (const auto* i = n.as_integer()) {
    out << i->get();
  } else if (const auto* b = n.as_boolean()) {
    out << (b->get() ? "true" : "false");
  } else {
    n.visit([&out](const auto& v) { out << v; });  // dates and times
  }
}

}  // namespace

std::string TomlText(const toml::table& t) {
  std::ostringstream out;
  for (const auto& [k, v] : t) {
    WriteTomlKey(out, k.str());
    out << " = ";
    WriteTomlValue(out, v);
    out << '\n';
  }
  return out.str();
}

}  // namespace hil::config
