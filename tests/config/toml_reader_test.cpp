// The TOML layer (common/config/toml_reader.hpp, toml_guard.hpp): every
// getter's error names the file, the key and the reason; unknown keys are
// refused; the first error is the one kept; the guard refuses what it must
// and lets every other character through to the value unchanged.
#include "common/config/toml_reader.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "common/config/toml_guard.hpp"

namespace {

using hil::config::ConfigError;
using hil::config::FirstError;
using hil::config::Table;

const std::string kFile = "spec.toml";

// The first error of reading `text` with `read` (nullopt: none).
std::optional<ConfigError> ErrorOf(const std::string& text,
                                   const std::function<void(Table&)>& read) {
  auto parsed = hil::config::ParseText(text, kFile);
  if (!parsed) return parsed.error;
  FirstError errors(kFile);
  Table root(&errors, "", &*parsed.value);
  read(root);
  return errors.error();
}

void ExpectError(const std::string& text, const std::function<void(Table&)>& read,
                 const std::string& key, const std::string& reason) {
  const auto e = ErrorOf(text, read);
  ASSERT_TRUE(e.has_value()) << text;
  EXPECT_EQ(e->file, kFile) << e->Message();
  EXPECT_EQ(e->key, key) << e->Message();
  EXPECT_NE(e->reason.find(reason), std::string::npos) << e->Message();
  EXPECT_EQ(e->Message(), kFile + ": " + key + ": " + e->reason);
}

TEST(TomlReader, NumberGettersNameFileKeyAndReason) {
  ExpectError(
      "x = 1\n", [](Table& t) { t.Number("y"); }, "y", "missing (required)");
  ExpectError(
      "x = \"a\"\n", [](Table& t) { t.Number("x"); }, "x", "must be a number");
  ExpectError(
      "x = inf\n", [](Table& t) { t.Number("x"); }, "x", "must be finite");
  ExpectError(
      "x = nan\n", [](Table& t) { t.Number("x", 1.0); }, "x", "must be finite");
  ExpectError(
      "x = 3\n", [](Table& t) { t.InRange("x", 0.0, 2.0); }, "x", "must be in [0, 2] (got 3)");
  ExpectError(
      "x = 0\n", [](Table& t) { t.Positive("x"); }, "x", "must be > 0 (got 0)");
  ExpectError(
      "x = -1\n", [](Table& t) { t.NonNegative("x", 1.0); }, "x", "must be >= 0 (got -1)");
  ExpectError(
      "x = 2.5\n", [](Table& t) { t.Whole("x", 1, 10); }, "x",
      "must be a whole number in [1, 10] (got 2.5)");
  ExpectError(
      "x = 11\n", [](Table& t) { t.Whole("x", 1, 10); }, "x", "whole number");
  ExpectError(
      "x = [1, 2]\n", [](Table& t) { t.Numbers("x", 3); }, "x", "must have 3 entries (got 2)");
  ExpectError(
      "x = [1, \"b\", 3]\n", [](Table& t) { t.Numbers("x", 3); }, "x[1]", "must be a number");
  ExpectError(
      "x = 1\n", [](Table& t) { t.Numbers("x", 3); }, "x", "must be an array of 3 numbers");
  ExpectError(
      "x = []\n", [](Table& t) { t.NumberList("x"); }, "x", "empty");
  ExpectError(
      "x = [1, inf]\n", [](Table& t) { t.NumberList("x"); }, "x[1]", "must be a finite number");
}

TEST(TomlReader, FallbacksAndGoodValues) {
  const auto e = ErrorOf("a = 2\nb = 1.5\nc = [1, 2.5]\nd = \"log\"\n", [](Table& t) {
    EXPECT_EQ(t.Number("a"), 2.0);
    EXPECT_EQ(t.Positive("b"), 1.5);
    EXPECT_EQ(t.Number("absent", 7.0), 7.0);
    EXPECT_EQ(t.NumberList("c"), (std::vector<double>{1.0, 2.5}));
    EXPECT_EQ(t.String("d", {"linear", "log"}, "linear"), "log");
    EXPECT_EQ(t.String("e", {"linear", "log"}, "linear"), "linear");
    t.RejectUnknown();
  });
  EXPECT_FALSE(e.has_value()) << e->Message();
}

TEST(TomlReader, StringAndTableGettersNameFileKeyAndReason) {
  ExpectError(
      "s = \"cubic\"\n",
      [](Table& t) {
        t.String("s", {"linear", "log"});
      },
      "s", "unknown value \"cubic\" (expected one of: linear, log)");
  ExpectError(
      "s = 1\n", [](Table& t) { t.String("s", {"linear"}); }, "s", "must be a string");
  ExpectError(
      "x = 1\n", [](Table& t) { t.String("s", {"linear"}); }, "s", "missing (required)");
  ExpectError(
      "s = 1\n", [](Table& t) { t.Text("s"); }, "s", "must be a string");
  ExpectError(
      "s = [\"a\", 2]\n", [](Table& t) { t.StringList("s", {}); }, "s[1]", "must be a string");
  ExpectError(
      "s = [\"a\", \"c\"]\n",
      [](Table& t) {
        t.StringList("s", {"a", "b"});
      },
      "s[1]", "must be one of \"a\", \"b\"");
  ExpectError(
      "s = [\"c\"]\n",
      [](Table& t) {
        t.StringList("s", {"a", "b"}, "a letter");
      },
      "s[0]", "must be a letter (\"a\", \"b\")");
  ExpectError(
      "t = 1\n", [](Table& t) { t.Sub("t", true); }, "t", "must be a table");
  ExpectError(
      "x = 1\n", [](Table& t) { t.Sub("t", true); }, "t", "missing table (required)");
  ExpectError(
      "t = 1\n", [](Table& t) { t.Array("t"); }, "t", "must be an array");
  ExpectError(
      "t = [{a = 1}, 2]\n", [](Table& t) { t.Tables("t"); }, "t[1]", "must be a table");
  // A key below tables and arrays carries its whole path.
  ExpectError(
      "[a.b]\nc = [{d = -1}]\n",
      [](Table& t) {
        Table b = t.Sub("a", true).Sub("b", true);
        for (Table& e : b.Tables("c")) e.Positive("d");
      },
      "a.b.c[0].d", "must be > 0");
}

TEST(TomlReader, UnknownKeysAreRefused) {
  ExpectError(
      "k1 = 1\nk3 = 2\n",
      [](Table& t) {
        t.Number("k1");
        t.RejectUnknown();
      },
      "k3", "unknown key");
  ExpectError(
      "[run]\nrate = 1\nspeed = 2\n",
      [](Table& t) {
        Table run = t.Sub("run", true);
        run.Number("rate");
        run.RejectUnknown();
      },
      "run.speed", "unknown key");
  ExpectError(
      "a = 1\ncolour = 2\n",
      [](Table& t) {
        t.RejectUnknown({"a", "b"});
      },
      "colour", "unknown key");
  // A quoted key with characters toml++ cannot classify is named as written.
  ExpectError(
      "\"\u03b2eta\" = 1\n", [](Table& t) { t.RejectUnknown(); }, "\u03b2eta", "unknown key");
}

TEST(TomlReader, TheFirstErrorIsKept) {
  const auto e = ErrorOf("a = -1\nb = \"x\"\n", [](Table& t) {
    t.Positive("a");
    EXPECT_FALSE(t.ok());
    t.String("b", {"y"});
    t.Fail("c", "later");
  });
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->key, "a");
}

TEST(TomlReader, ParseErrorsNameTheFileAndWhere) {
  EXPECT_EQ(hil::config::ParseText("", kFile).error.Message(), kFile + ": the file is empty");
  EXPECT_EQ(hil::config::ParseText("# only\n\n", kFile).error.Message(),
            kFile + ": the file is empty (only comments or white space)");
  const auto syntax = hil::config::ParseText("a = [\n", kFile);
  ASSERT_FALSE(syntax);
  EXPECT_EQ(syntax.error.file, kFile);
  EXPECT_NE(syntax.error.reason.find("TOML syntax error at line 1"), std::string::npos)
      << syntax.error.Message();
}

TEST(TomlReader, SpecTextNamesWhatIsMissing) {
  hil::config::ConfigError e;
  EXPECT_FALSE(hil::config::ReadSpecText("/nonexistent/a.toml", "sweep spec", &e));
  EXPECT_EQ(e.Message(), "/nonexistent/a.toml: no such file");
  const std::string dir = testing::TempDir();
  EXPECT_FALSE(hil::config::ReadSpecText(dir, "sweep spec", &e));
  EXPECT_EQ(e.Message(), dir + ": is a directory, not a sweep spec");
  EXPECT_FALSE(hil::config::ReadSpecText("/dev/zero", "sweep spec", &e));
  EXPECT_EQ(e.Message(), "/dev/zero: is a device, not a sweep spec");
}

// toml++ 3.3.0's is_non_ascii_horizontal_whitespace() falls to its
// TOML_UNREACHABLE exactly for these, and for no other code point.
TEST(TomlGuard, TheCodePointsTomlCannotClassify) {
  const uint32_t ranges[][2] = {
      {0xA1, 0x499}, {0x2C5E, 0x2FFF}, {0x3001, 0x3057}, {0xFB26, 0xFEFE}};
  uint32_t count = 0;
  for (uint32_t cp = 0; cp <= 0x10FFFF; ++cp) count += hil::config::TomlCannotClassify(cp);
  uint32_t expected = 0;
  for (const auto& r : ranges) {
    expected += r[1] - r[0] + 1;
    EXPECT_TRUE(hil::config::TomlCannotClassify(r[0]));
    EXPECT_TRUE(hil::config::TomlCannotClassify(r[1]));
    EXPECT_FALSE(hil::config::TomlCannotClassify(r[0] - 1));
    EXPECT_FALSE(hil::config::TomlCannotClassify(r[1] + 1));
  }
  EXPECT_EQ(count, expected);
  EXPECT_FALSE(hil::config::TomlCannotClassify(0xA0));    // no-break space: whitespace
  EXPECT_FALSE(hil::config::TomlCannotClassify(0x3000));  // ideographic space
  EXPECT_FALSE(hil::config::TomlCannotClassify(0xFEFF));  // BOM
}

TEST(TomlGuard, RefusedCharactersNameLineAndColumn) {
  struct Case {
    std::string text;
    std::string error;
  };
  const Case cases[] = {
      {std::string("a = 1\nb = \"x\0\"\n", 13), "line 2, column 7: NUL byte"},
      {"a = \"\x01\"\n", "line 1, column 6: control character 0x01"},
      {"a = 1\r\n\rb = 2\n", "line 2, column 1: CR not followed by LF"},
      {"a = \"\xff\"\n", "line 1, column 6: invalid UTF-8"},
      {"a = \"\xc0\xaf\"\n", "line 1, column 6: invalid UTF-8"},      // overlong '/'
      {"a = \"\xed\xa0\x80\"\n", "line 1, column 6: invalid UTF-8"},  // a surrogate
      {"a = 0\u046bT\n", "line 1, column 6: non-ASCII character outside a comment or a string"},
      {"a = [1, \u3001]\n", "line 1, column 9: non-ASCII character outside"},
      {"a = \"\U000F00A1\"\n", "line 1, column 6: plane-15 private-use character"},
      {"a = \"x\\\u00e9\"\n", "line 1, column 7: non-ASCII character after a backslash"},
      {"a = \"\"\"x \\\n  \u00e9\"\"\"\n",
       "line 2, column 3: non-ASCII character right after a line-ending backslash"},
  };
  for (const Case& c : cases) {
    const std::string bad = hil::config::BadCharacter(c.text);
    EXPECT_EQ(bad.substr(0, c.error.size()), c.error) << c.text;
    const auto parsed = hil::config::ParseText(c.text, kFile);
    ASSERT_FALSE(parsed) << c.text;
    EXPECT_EQ(parsed.error.Message(), kFile + ": " + bad);
  }
}

// Inside strings and comments every character is text, and reaches the value
// as written, those toml++ cannot classify included.
TEST(TomlGuard, StringsKeepEveryCharacter) {
  const std::vector<std::string> texts = {
      "\u00e9\u00e8 \u03b2\u03c0\u03b8 \u0416",  // Latin-1 accents, Greek, Cyrillic
                                                 // (U+00A1..U+0499)
      "\u2c5e\u2e80\u3001\u3002\u3057",          // CJK radicals and punctuation
      "\ufb26\ufdfa\ufefe",                      // presentation forms
      "\u00a0\u3000\u2014\u2264 \U0001F600",     // classified fine: kept too
  };
  for (const std::string& s : texts) {
    for (const std::string& quoted :
         {"\"" + s + "\"", "'" + s + "'", "\"\"\"\n" + s + "\"\"\"", "'''" + s + "'''"}) {
      const std::string text = "# " + s + "\na = " + quoted + " # " + s + "\nb = [\"" + s + "\"]\n";
      ASSERT_EQ(hil::config::BadCharacter(text), "") << text;
      std::string a, b;
      const auto e = ErrorOf(text, [&](Table& t) {
        a = t.Text("a");
        b = t.StringList("b", {}).at(0);
        t.RejectUnknown();
      });
      EXPECT_FALSE(e.has_value()) << e->Message();
      EXPECT_EQ(a, s);
      EXPECT_EQ(b, s);
    }
  }
}

// A scenario whose name and description hold such characters loads, the name
// as written (it was refused while the guard refused them in strings).
TEST(TomlGuard, AScenarioMayNameItselfInAnyScript) {
  const std::string path =
      std::string(HIL_SOURCE_DIR) + "/tests/fuzz/corpus/scenario/strings_non_ascii.toml";
  const auto s = hil::config::LoadScenario(path);
  ASSERT_TRUE(s) << s.error.Message();
  EXPECT_EQ(s.value->controller.name, "example2_spsd \u03b2 \u00e9 \u3001 \ufb30");
  EXPECT_TRUE(hil::config::LoadControllerSide(path));
}

TEST(TomlGuard, ShieldAndUnshieldAreInverse) {
  std::string all;
  for (uint32_t cp = 0x80; cp <= 0x10FFFF; cp += 7) {
    if (cp >= 0xD800 && cp <= 0xDFFF) continue;
    char32_t c = cp;
    std::string u8;
    if (c < 0x800) {
      u8 = {static_cast<char>(0xC0 | (c >> 6)), static_cast<char>(0x80 | (c & 0x3F))};
    } else if (c < 0x10000) {
      u8 = {static_cast<char>(0xE0 | (c >> 12)), static_cast<char>(0x80 | ((c >> 6) & 0x3F)),
            static_cast<char>(0x80 | (c & 0x3F))};
    } else {
      u8 = {static_cast<char>(0xF0 | (c >> 18)), static_cast<char>(0x80 | ((c >> 12) & 0x3F)),
            static_cast<char>(0x80 | ((c >> 6) & 0x3F)), static_cast<char>(0x80 | (c & 0x3F))};
    }
    if (cp >= 0xF0000 && cp <= 0xFFFFD) continue;  // refused by BadCharacter
    all += u8;
  }
  const std::string shielded = hil::config::Shield(all);
  EXPECT_NE(shielded, all);
  EXPECT_EQ(hil::config::Unshield(shielded), all);
}

}  // namespace
