// The character guard (toml_guard.hpp): a lexer of TOML's comments and
// strings just precise enough to tell where toml++ classifies a character,
// and the shield of the code points it cannot classify.
#include "common/config/toml_guard.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdio>

namespace hil::config {
namespace {

// Plane-15 private use: Shield's image of cp is kShieldBase + cp.
constexpr uint32_t kShieldBase = 0xF0000;
constexpr uint32_t kShieldLast = 0xFFFFD;

// The length of the UTF-8 sequence at p[0..n) and its code point, or 0 when
// it is not a valid one (a bad lead or continuation byte, an overlong form, a
// surrogate, beyond U+10FFFF, cut off by the end).
std::size_t DecodeUtf8(const unsigned char* p, std::size_t n, uint32_t* cp) {
  const unsigned char c = p[0];
  if (c < 0x80) {
    *cp = c;
    return 1;
  }
  const std::size_t len = (c & 0xE0) == 0xC0   ? 2
                          : (c & 0xF0) == 0xE0 ? 3
                          : (c & 0xF8) == 0xF0 ? 4
                                               : 0;
  if (len == 0 || len > n) return 0;
  uint32_t v = c & (len == 2 ? 0x1F : len == 3 ? 0x0F : 0x07);
  for (std::size_t j = 1; j < len; ++j) {
    if ((p[j] & 0xC0) != 0x80) return 0;
    v = (v << 6) | (p[j] & 0x3F);
  }
  const uint32_t min_cp = len == 2 ? 0x80 : len == 3 ? 0x800 : 0x10000;
  if (v < min_cp || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF)) return 0;
  *cp = v;
  return len;
}

void EncodeUtf8(uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    *out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    *out += static_cast<char>(0xC0 | (cp >> 6));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    *out += static_cast<char>(0xE0 | (cp >> 12));
    *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    *out += static_cast<char>(0xF0 | (cp >> 18));
    *out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    *out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// Every code point of valid UTF-8 `text` through `map`.
template <typename Map>
std::string MapCodePoints(const std::string& text, Map map) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  std::string out;
  out.reserve(text.size() + text.size() / 4);
  for (std::size_t i = 0; i < text.size();) {
    uint32_t cp = 0;
    const std::size_t len = DecodeUtf8(p + i, text.size() - i, &cp);
    if (len == 0) {  // not from BadCharacter-checked text: kept as it is
      out += text[i++];
      continue;
    }
    EncodeUtf8(map(cp), &out);
    i += len;
  }
  return out;
}

// One pass over a spec's text: where TOML's comments and strings are, and
// the first character the guard refuses. A quote opens a string only where a
// key or a value may begin (at the line's start or after = [ , { or, before
// the line's =, .; blanks aside): inside a bare value toml++ reads a quote as
// part of it. "..." and '...' end at the line's end (toml++ stops there with
// an error, reading no further), \ escapes the next character in basic
// strings, and a multi-line string closes on a run of 3 to 5 quotes.
class CharacterScan {
 public:
  explicit CharacterScan(const std::string& text)
      : p_(reinterpret_cast<const unsigned char*>(text.data())), n_(text.size()) {}

  std::string Run() {
    if (n_ >= 3 && p_[0] == 0xEF && p_[1] == 0xBB && p_[2] == 0xBF) i_ = 3;  // BOM
    while (i_ < n_) {
      const std::string bad = p_[i_] < 0x80 ? AsciiStep() : MultiByteStep();
      if (!bad.empty()) return At(bad);
    }
    return "";
  }

 private:
  enum class In { kCode, kComment, kBasic, kLiteral, kMultiBasic, kMultiLiteral };

  std::string At(const std::string& what) const {
    return "line " + std::to_string(line_) + ", column " + std::to_string(column_) + ": " + what;
  }

  std::size_t RunOf(std::size_t i, unsigned char q) const {
    std::size_t k = 0;
    while (i + k < n_ && p_[i + k] == q) ++k;
    return k;
  }

  // At quote q inside a string of q: a one-line string ends here; a
  // multi-line one on a run of 3 to 5 quotes. The bytes it consumes.
  std::size_t CloseAt(unsigned char q) {
    if (in_ == In::kBasic || in_ == In::kLiteral) {
      in_ = In::kCode;
    } else {
      const std::size_t run = RunOf(i_, q);
      if (run < 3) return 1;
      in_ = In::kCode;
      return std::min<std::size_t>(run, 5);
    }
    return 1;
  }

  bool OpensString() const {
    return last_ == 0 || last_ == '=' || last_ == '[' || last_ == ',' || last_ == '{' ||
           (last_ == '.' && !seen_equals_);
  }

  // The bytes an ASCII character of code consumes (3 for a ''' or """ opening).
  std::size_t CodeStep(unsigned char c) {
    std::size_t len = 1;
    if (c == '#') {
      in_ = In::kComment;
    } else if ((c == '"' || c == '\'') && OpensString()) {
      const bool multi = RunOf(i_, c) >= 3;
      in_ = c == '"' ? (multi ? In::kMultiBasic : In::kBasic)
                     : (multi ? In::kMultiLiteral : In::kLiteral);
      len = multi ? 3 : 1;
    }
    if (c == '=') seen_equals_ = true;
    if (c != ' ' && c != '\t') last_ = c;  // a string's close sets it to its quote
    return len;
  }

  // An ASCII character inside a basic string: an escape, a close, or text.
  std::size_t BasicStep(unsigned char c, std::string* bad) {
    if (c == '\\' && i_ + 1 < n_ && p_[i_ + 1] >= 0x80) {
      // No escape is non-ASCII, and toml++ asks whether it is whitespace.
      *bad = "non-ASCII character after a backslash (no such escape)";
      return 0;
    }
    if (c == '\\' && in_ == In::kMultiBasic) {
      std::size_t j = i_ + 1;
      while (j < n_ && (p_[j] == ' ' || p_[j] == '\t' || p_[j] == '\r')) ++j;
      // A line-ending backslash: toml++ skips blanks and newlines after it and
      // asks is_horizontal_whitespace() about the next character.
      if (j < n_ && p_[j] == '\n') {
        trimming_ = true;
        return 1;
      }
    }
    if (c == '\\' && i_ + 1 < n_ && p_[i_ + 1] != '\n' && p_[i_ + 1] < 0x80) return 2;
    if (c == '"') {
      const std::size_t len = CloseAt(c);
      if (in_ == In::kCode) last_ = c;
      return len;
    }
    return 1;
  }

  // A control character or a lone CR, or "".
  std::string ControlCharacter(unsigned char c) const {
    if (c == 0) return "NUL byte (not allowed in TOML)";
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", c);
      return std::string("control character ") + hex + " (not allowed in TOML)";
    }
    if (c == '\r' && (i_ + 1 >= n_ || p_[i_ + 1] != '\n')) return "CR not followed by LF";
    return "";
  }

  void NewLine() {
    if (in_ == In::kComment || in_ == In::kBasic || in_ == In::kLiteral) in_ = In::kCode;
    last_ = 0;
    seen_equals_ = false;
    ++line_;
    column_ = 1;
    ++i_;
  }

  std::string AsciiStep() {
    const unsigned char c = p_[i_];
    if (trimming_ && c != ' ' && c != '\t' && c != '\r' && c != '\n') trimming_ = false;
    if (std::string bad = ControlCharacter(c); !bad.empty()) return bad;
    if (c == '\n') {
      NewLine();
      return "";
    }
    std::size_t len = 1;  // bytes this step consumes (all on one line)
    std::string bad;
    switch (in_) {
      case In::kCode:
        len = CodeStep(c);
        break;
      case In::kComment:
        break;
      case In::kBasic:
      case In::kMultiBasic:
        if (!trimming_) len = BasicStep(c, &bad);
        break;
      case In::kLiteral:
      case In::kMultiLiteral:
        if (c == '\'') {
          len = CloseAt(c);
          if (in_ == In::kCode) last_ = c;
        }
        break;
    }
    i_ += len;
    column_ += len;
    return bad;
  }

  std::string MultiByteStep() {
    if (trimming_) {
      return "non-ASCII character right after a line-ending backslash (not readable here)";
    }
    uint32_t cp = 0;
    const std::size_t len = DecodeUtf8(p_ + i_, n_ - i_, &cp);
    if (len == 0) return "invalid UTF-8";
    if (cp >= kShieldBase && cp <= kShieldLast) {
      return "plane-15 private-use character (U+F0000..U+FFFFD: reserved by the reader)";
    }
    if (in_ == In::kCode) {
      return "non-ASCII character outside a comment or a string (keys and values are ASCII)";
    }
    i_ += len;
    ++column_;
    return "";
  }

  const unsigned char* p_;
  std::size_t n_;
  std::size_t i_ = 0;
  std::size_t line_ = 1, column_ = 1;
  In in_ = In::kCode;
  unsigned char last_ = 0;    // the last non-blank character of code on this line (0: none)
  bool seen_equals_ = false;  // on this line: after it, '.' is inside a bare value
  bool trimming_ = false;     // after a line-ending backslash, before the next text
};

}  // namespace

bool TomlCannotClassify(uint32_t cp) {
  return (cp >= 0xA1 && cp <= 0x499) || (cp >= 0x2C5E && cp <= 0x2FFF) ||
         (cp >= 0x3001 && cp <= 0x3057) || (cp >= 0xFB26 && cp <= 0xFEFE);
}

std::string BadCharacter(const std::string& text) { return CharacterScan(text).Run(); }

std::string Shield(const std::string& text) {
  return MapCodePoints(text,
                       [](uint32_t cp) { return TomlCannotClassify(cp) ? kShieldBase + cp : cp; });
}

std::string Unshield(const std::string& text) {
  return MapCodePoints(text, [](uint32_t cp) {
    return cp > kShieldBase && TomlCannotClassify(cp - kShieldBase) ? cp - kShieldBase : cp;
  });
}

}  // namespace hil::config
