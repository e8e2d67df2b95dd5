// The character guard of the TOML layer (toml_reader.hpp): what every spec's
// text goes through before toml++ parses it. Host-only.
//
// Debian 12's toml++ 3.3.0 reaches __builtin_unreachable (undefined
// behaviour) in is_non_ascii_horizontal_whitespace() for the code points
// TomlCannotClassify() holds (U+00A1..U+0499, U+2C5E..U+2FFF,
// U+3001..U+3057, U+FB26..U+FEFE: the ranges its generated table has no case
// for), and its parser asks that function about every character outside a
// comment or a string, after a backslash in a multi-line basic string and
// after a line-ending backslash. It also asserts on a NUL byte.
//
// Two layers, so that no lexing mistake can ever let such a code point through:
//  - BadCharacter() refuses, with the line and column, what TOML 1.0 forbids
//    anyway and where toml++ would classify a non-ASCII character: invalid
//    UTF-8, NUL and control characters, non-ASCII outside comments and strings
//    (keys and bare values are ASCII), non-ASCII right after a backslash or a
//    line-ending backslash in a basic string, and U+F0000..U+FFFFD (plane-15
//    private use, which Shield() uses as its image).
//  - Shield() maps every code point toml++ cannot classify (anywhere: in a
//    string, a comment, or a place BadCharacter misjudged) to U+F0000 + cp,
//    which toml++ classifies as "not whitespace"; Unshield() maps it back in
//    the parsed strings and keys. So a string may hold any character (Greek,
//    accents, CJK punctuation), and toml++ sees none of those it cannot read.
#pragma once

#include <cstdint>
#include <string>

namespace hil::config {

/// The code points toml++ 3.3.0's whitespace classification has no case for.
[[nodiscard]] bool TomlCannotClassify(uint32_t cp);

/// Where `text` breaks the guard's rules (above), as "line L, column C: what",
/// or "" when it keeps them. A BOM at the very start is allowed.
[[nodiscard]] std::string BadCharacter(const std::string& text);

/// `text` (valid UTF-8: BadCharacter returned "") with every code point cp
/// for which TomlCannotClassify(cp) holds written as U+F0000 + cp.
[[nodiscard]] std::string Shield(const std::string& text);

/// The inverse of Shield on a string toml++ parsed from shielded text.
[[nodiscard]] std::string Unshield(const std::string& text);

}  // namespace hil::config
