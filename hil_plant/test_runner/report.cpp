// Console lines, JUnit XML and the HTML report (report.hpp).
#include "hil_plant/test_runner/report.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hil::plant::test {
namespace {

std::string Seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", s);
  return b;
}

std::string Attr(const char* name, const std::string& v) {
  return std::string(" ") + name + "=\"" + Escape(v) + "\"";
}

// One <testcase>: its value in the message (failure/error) or in system-out.
std::string JunitCase(const std::string& suite, const Outcome& o, double time_s) {
  std::string x = "    <testcase" + Attr("classname", suite) + Attr("name", o.name) +
                  Attr("time", Seconds(time_s)) + ">\n";
  const std::string summary = o.kind + ": measured " + o.value_text + ", bound " + o.bound_text;
  if (o.verdict == Verdict::kFail) {
    x += "      <failure" + Attr("message", summary) + Attr("type", o.kind) + ">" +
         Escape(o.claim) + "</failure>\n";
  } else if (o.verdict == Verdict::kError) {
    x += "      <error" + Attr("message", summary + ": " + o.message) + Attr("type", o.kind) +
         "/>\n";
  }
  x += "      <system-out>" + Escape(summary + (o.claim.empty() ? "" : " (" + o.claim + ")")) +
       "</system-out>\n";
  return x + "    </testcase>\n";
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;margin:2em;color:#222}"
    "table{border-collapse:collapse;margin:0.5em 0}"
    "td,th{border:1px solid #bbb;padding:3px 8px;text-align:left}"
    "th{background:#eee}.PASS{background:#c8f0c8}.FAIL{background:#f6b8b8}"
    ".ERROR{background:#f6dc9c}.SKIP{background:#ddd}img{max-width:48%;margin:4px}"
    "h2{border-top:2px solid #888;padding-top:0.5em}";

std::string ChecksTable(const CaseResult& r) {
  std::string h =
      "<table><tr><th>check</th><th>kind</th><th>measured</th><th>bound</th>"
      "<th>verdict</th><th>claim / why</th></tr>\n";
  for (const Outcome& o : r.outcomes) {
    const char* v = ToString(o.verdict);
    const std::string note = o.message.empty() ? o.claim : o.claim + " — " + o.message;
    h += "<tr><td>" + Escape(o.name) + "</td><td>" + Escape(o.kind) + "</td><td>" +
         Escape(o.value_text) + "</td><td>" + Escape(o.bound_text) + "</td><td class=\"" + v +
         "\">" + v + "</td><td>" + Escape(note) + "</td></tr>\n";
  }
  return h + "</table>\n";
}

std::string CaseSection(const CaseResult& r) {
  const Case& c = *r.test;
  const char* verdict = r.skipped ? "SKIP" : r.Failed() ? "FAIL" : "PASS";
  std::string h = "<h2 id=\"" + Escape(c.name) + "\">" + Escape(c.name) + " <span class=\"" +
                  verdict + "\">" + verdict + "</span></h2>\n<p>" + Escape(c.description) +
                  "</p>\n<p>test file <code>" + Escape(c.file) + "</code>, scenario <code>" +
                  Escape(c.scenario_file) + "</code>";
  if (r.skipped) return h + "; not run in this mode</p>\n";
  h += ", run <code>" + Escape(r.run_dir) + "</code>, " + Seconds(r.wall_s) + " s</p>\n";
  if (!r.bundle_dir.empty()) h += "<p>bundle: <code>" + Escape(r.bundle_dir) + "</code></p>\n";
  h += ChecksTable(r);
  for (const std::string& png : r.pngs) {
    h += "<img alt=\"" + Escape(std::filesystem::path(png).filename().string()) +
         "\" src=\"data:image/png;base64," + Base64(ReadBytes(png)) + "\">\n";
  }
  return h;
}

}  // namespace

bool CaseResult::Failed() const {
  for (const Outcome& o : outcomes) {
    if (o.verdict != Verdict::kPass) return true;
  }
  return false;
}

Totals Count(const std::vector<CaseResult>& results) {
  Totals t;
  for (const CaseResult& r : results) {
    ++t.cases;
    if (r.skipped) ++t.skipped;
    for (const Outcome& o : r.outcomes) {
      ++t.checks;
      if (o.verdict == Verdict::kFail) ++t.failures;
      if (o.verdict == Verdict::kError) ++t.errors;
    }
  }
  return t;
}

std::string ConsoleLines(const CaseResult& r) {
  std::string out;
  char line[512];
  for (const Outcome& o : r.outcomes) {
    std::snprintf(line, sizeof line, "%-5s %s / %s: %s (bound %s)%s%s\n", ToString(o.verdict),
                  r.test->name.c_str(), o.name.c_str(), o.value_text.c_str(), o.bound_text.c_str(),
                  o.message.empty() || o.verdict == Verdict::kFail ? "" : ": ",
                  o.verdict == Verdict::kFail ? "" : o.message.c_str());
    out += line;
  }
  return out;
}

std::string JunitXml(const std::vector<CaseResult>& results, const std::string& mode) {
  const Totals all = Count(results);
  double total_s = 0;
  for (const CaseResult& r : results) total_s += r.wall_s;
  std::string x =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites" + Attr("name", "hil-test " + mode) +
      Attr("tests", std::to_string(all.checks)) + Attr("failures", std::to_string(all.failures)) +
      Attr("errors", std::to_string(all.errors)) + Attr("time", Seconds(total_s)) + ">\n";
  for (const CaseResult& r : results) {
    if (r.skipped) continue;
    const Totals t = Count({r});
    const std::string suite = r.test->name + "." + mode;
    x += "  <testsuite" + Attr("name", suite) + Attr("tests", std::to_string(t.checks)) +
         Attr("failures", std::to_string(t.failures)) + Attr("errors", std::to_string(t.errors)) +
         Attr("skipped", "0") + Attr("time", Seconds(r.wall_s)) + Attr("file", r.test->file) +
         ">\n";
    const double per = r.outcomes.empty() ? 0 : r.wall_s / static_cast<double>(r.outcomes.size());
    for (const Outcome& o : r.outcomes) x += JunitCase(suite, o, per);
    x += "  </testsuite>\n";
  }
  return x + "</testsuites>\n";
}

std::string HtmlReport(const std::vector<CaseResult>& results, const std::string& mode,
                       const std::string& build_id) {
  const Totals t = Count(results);
  std::string h = std::string("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\">") +
                  "<title>hil-test " + Escape(mode) + "</title><style>" + kStyle +
                  "</style></head><body>\n<h1>hil-test, mode " + Escape(mode) + "</h1>\n<p>" +
                  std::to_string(t.cases - t.skipped) + " case(s) run, " +
                  std::to_string(t.skipped) + " skipped; " + std::to_string(t.checks) +
                  " check(s): " + std::to_string(t.checks - t.failures - t.errors) + " passed, " +
                  std::to_string(t.failures) + " failed, " + std::to_string(t.errors) +
                  " not evaluated. Build " + Escape(build_id) +
                  ".</p>\n<table><tr><th>case</th>"
                  "<th>verdict</th><th>checks</th></tr>\n";
  for (const CaseResult& r : results) {
    const char* v = r.skipped ? "SKIP" : r.Failed() ? "FAIL" : "PASS";
    h += "<tr><td><a href=\"#" + Escape(r.test->name) + "\">" + Escape(r.test->name) +
         "</a></td><td class=\"" + v + "\">" + v + "</td><td>" + std::to_string(r.outcomes.size()) +
         "</td></tr>\n";
  }
  h += "</table>\n";
  for (const CaseResult& r : results) h += CaseSection(r);
  return h + "</body></html>\n";
}

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(v >> s) & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string Escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace hil::plant::test
