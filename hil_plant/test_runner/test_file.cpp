// Test files: reading, validation and the resolved scenario (test_file.hpp).
#include "hil_plant/test_runner/test_file.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <utility>

#include "common/config/toml_reader.hpp"
#include "common/config/toml_writer.hpp"
#include "hil_plant/test_runner/scenario_edit.hpp"

namespace hil::plant::test {
namespace {

using config::ConfigError;
using config::Table;

struct ModeName {
  const char* name;
  Mode mode;
};
constexpr ModeName kModeNames[] = {
    {"sim", Mode::kSim}, {"lockstep", Mode::kLockstep}, {"realtime", Mode::kRealtime}};

// Each kind: its name, the modes that can evaluate it (sim, lockstep,
// realtime) and whether it is judged without a bound.
struct KindRow {
  const char* name;
  CheckKind kind;
  bool sim, lockstep, realtime, boundless;
};
constexpr KindRow kKinds[] = {
    {"settling_time", CheckKind::kSettlingTime, true, true, true, false},
    {"overshoot", CheckKind::kOvershoot, true, true, true, false},
    {"steady_state_error", CheckKind::kSteadyStateError, true, true, true, false},
    {"rms_error", CheckKind::kRmsError, true, true, true, false},
    {"max_abs_error", CheckKind::kMaxAbsError, true, true, true, false},
    {"never_saturated", CheckKind::kNeverSaturated, true, true, true, true},
    {"saturated_share", CheckKind::kSaturatedShare, true, true, true, false},
    {"max_abs_tau_over_T", CheckKind::kMaxAbsTauOverT, true, true, true, false},
    {"u_grows", CheckKind::kUGrows, true, true, true, false},
    {"rms_error_ratio", CheckKind::kRmsErrorRatio, true, true, true, false},
    {"safe_state_within", CheckKind::kSafeStateWithin, true, true, true, false},
    {"recovered_within", CheckKind::kRecoveredWithin, true, true, true, false},
    {"latency_p99", CheckKind::kLatencyP99, false, false, true, false},
    {"overrun_share", CheckKind::kOverrunShare, false, false, true, false},
    {"frames_rejected", CheckKind::kFramesRejected, false, true, true, false},
    {"bit_identical", CheckKind::kBitIdentical, false, true, false, true},
    {"bus_record_complete", CheckKind::kBusRecordComplete, false, true, true, true},
};

const KindRow& RowOf(CheckKind k) {
  for (const KindRow& r : kKinds) {
    if (r.kind == k) return r;
  }
  return kKinds[0];
}

std::string Resolve(const std::string& test_file, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute()) return path;
  const std::filesystem::path dir = std::filesystem::path(test_file).parent_path();
  return (dir / p).lexically_normal().string();
}

bool GoodName(const std::string& n) {
  return !n.empty() && n.size() <= 100 && n[0] != '.' &&
         std::all_of(n.begin(), n.end(), [](char c) {
           return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
         });
}

// The scenario file at `path` parsed (the error under `key` of the test file).
std::optional<toml::table> ReadScenarioTable(Table& root, const std::string& key,
                                             const std::string& path) {
  ConfigError e;
  const std::optional<std::string> text = config::ReadSpecText(path, "scenario file", &e);
  if (!text) {
    root.Fail(key, e.Message());
    return std::nullopt;
  }
  config::Loaded<toml::table> parsed = config::ParseText(*text, path);
  if (!parsed) {
    root.Fail(key, parsed.error.Message());
    return std::nullopt;
  }
  // The files a scenario names relative to itself (an FMU plant, a reference
  // table) made absolute: the case's resolved scenario is written elsewhere.
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  for (const char* file_key : {"plant.fmu.path", "reference.table_file"}) {
    toml::node* n = parsed.value->at_path(file_key).node();
    if (n == nullptr || !n->is_string()) continue;
    const std::filesystem::path named(n->as_string()->get());
    if (named.is_relative()) *n->as_string() = (dir / named).lexically_normal().string();
  }
  return std::move(*parsed.value);
}

// `o` without what names the law (controller.*): the conditions of a case.
toml::table Conditions(const toml::table& o) {
  toml::table c = o;
  std::vector<std::string> drop;
  for (const auto& [k, v] : c) {
    const std::string key(k.str());
    if (key == "controller" || key.rfind("controller.", 0) == 0) drop.push_back(key);
  }
  for (const std::string& k : drop) c.erase(k);
  return c;
}

// The scenario `table` loaded as the scenario file `file` would be; its
// error recorded with the test file's name.
std::optional<config::Scenario> LoadResolved(Table& root, const std::string& text,
                                             const std::string& file) {
  auto loaded = config::LoadScenarioText(text, file);
  if (loaded) return std::move(*loaded.value);
  root.Record(ConfigError{
      {root.file(), loaded.error.key,
       loaded.error.reason + " (scenario " + file + " with the test's overrides and actions)"}});
  return std::nullopt;
}

struct Edits {
  const toml::table* overrides = nullptr;
  std::vector<Action> actions;
  const std::vector<ExtraOverride>* extra = nullptr;
};

// `base` with the edits applied (law edits only when `law`), as TOML.
std::string Edited(Table& root, toml::table base, const Edits& e, bool law) {
  if (e.overrides) {
    ApplyOverrides(base, law ? *e.overrides : Conditions(*e.overrides), root);
  }
  for (std::size_t i = 0; law && root.ok() && i < e.extra->size(); ++i) {
    const ExtraOverride& x = (*e.extra)[i];
    auto v = config::ParseText("v = " + x.value, "--set " + x.key);
    if (!v) {
      root.Record(v.error);
      break;
    }
    if (const std::string why = SetDotted(base, x.key, *v.value->get("v")); !why.empty()) {
      root.Record(ConfigError{{"--set", x.key, why}});
    }
  }
  const auto duration = base.at_path("run.duration_s").value<double>();
  if (root.ok()) ApplyActions(base, e.actions, duration.value_or(1e300), root);
  return config::TomlText(base);
}

}  // namespace

const char* ToString(Mode m) {
  for (const auto& n : kModeNames) {
    if (n.mode == m) return n.name;
  }
  return "?";
}

std::optional<Mode> ModeFromString(const std::string& s) {
  for (const auto& n : kModeNames) {
    if (s == n.name) return n.mode;
  }
  return std::nullopt;
}

std::vector<std::string> ModeNames() {
  std::vector<std::string> v;
  for (const auto& n : kModeNames) v.emplace_back(n.name);
  return v;
}

const char* ToString(CheckKind k) { return RowOf(k).name; }

std::vector<std::string> CheckKindNames() {
  std::vector<std::string> v;
  for (const KindRow& r : kKinds) v.emplace_back(r.name);
  return v;
}

bool Evaluable(CheckKind k, Mode m) {
  const KindRow& r = RowOf(k);
  return m == Mode::kSim ? r.sim : m == Mode::kLockstep ? r.lockstep : r.realtime;
}

bool Boundless(CheckKind k) { return RowOf(k).boundless; }

bool Case::Runs(Mode m) const { return std::find(modes.begin(), modes.end(), m) != modes.end(); }

Case Case::For(Mode m) const {
  Case c = *this;
  c.checks.clear();
  for (const Check& k : checks) {
    if (std::find(k.modes.begin(), k.modes.end(), m) != k.modes.end()) c.checks.push_back(k);
  }
  return c;
}

namespace {

// A window [t0, t1] within [0, duration]: `key` of `t`, or the fallback.
std::pair<double, double> ReadWindow(Table& t, const std::string& key, double duration,
                                     std::optional<std::pair<double, double>> fallback) {
  if (!t.Has(key)) {
    if (!fallback) t.Fail(key, "missing (required): [t0_s, t1_s]");
    return fallback.value_or(std::make_pair(0.0, duration));
  }
  const std::vector<double> w = t.Numbers(key, 2);
  if (!t.ok()) return {0.0, duration};
  if (!(w[0] >= 0.0 && w[1] > w[0])) {
    t.Fail(key, "must be [t0_s, t1_s] with 0 <= t0_s < t1_s (got [" + Table::Str(w[0]) + ", " +
                    Table::Str(w[1]) + "])");
  } else if (w[1] > duration) {
    t.Fail(key, "ends at " + Table::Str(w[1]) + " s, past the run's duration (" +
                    Table::Str(duration) + " s)");
  }
  return {w[0], w[1]};
}

void ReadBound(Table& t, Check& c) {
  const bool has = t.Has("min") || t.Has("max");
  if (Boundless(c.kind)) {
    if (has)
      t.Fail(t.Has("min") ? "min" : "max",
             std::string(ToString(c.kind)) + " takes no bound (it says what holds)");
    return;
  }
  if (!has) {
    t.Fail("max", "missing bound: give max and/or min");
    return;
  }
  if (t.Has("min")) c.min = t.Number("min");
  if (t.Has("max")) c.max = t.Number("max");
  if (c.min && c.max && *c.min > *c.max) t.Fail("min", "must not exceed max");
}

// The kind's own keys (band, baseline, against).
void ReadKindKeys(Table& t, Check& c, double duration, const std::string& file) {
  if (c.kind == CheckKind::kSettlingTime || c.kind == CheckKind::kRecoveredWithin) {
    c.band_rad = t.Positive("band_rad");
  }
  if (c.kind == CheckKind::kUGrows) {
    const auto b = ReadWindow(t, "baseline", duration, std::nullopt);
    c.baseline_t0_s = b.first;
    c.baseline_t1_s = b.second;
  }
  if (c.kind == CheckKind::kRmsErrorRatio) c.against = Resolve(file, t.Text("against"));
}

std::optional<Check> ReadCheck(Table& t, const Case& cs, double duration) {
  t.RejectUnknown({"name", "claim", "kind", "modes", "window", "min", "max", "band_rad", "baseline",
                   "against"});
  Check c;
  const std::string kind = t.String("kind", CheckKindNames());
  for (const KindRow& r : kKinds) {
    if (kind == r.name) c.kind = r.kind;
  }
  c.name = t.Has("name") ? t.Text("name") : kind;
  if (t.ok() && !GoodName(c.name)) t.Fail("name", "letters, digits, '_', '-', '.' only");
  if (t.Has("claim")) c.claim = t.Text("claim");
  c.modes = cs.modes;
  if (t.Has("modes")) {
    c.modes.clear();
    for (const std::string& m : t.StringList("modes", ModeNames(), "a mode")) {
      c.modes.push_back(*ModeFromString(m));
      if (!cs.Runs(c.modes.back())) t.Fail("modes", "mode " + m + " is not one of the case's");
    }
  }
  if (c.kind == CheckKind::kBitIdentical && !cs.live_faults.empty()) {
    t.Fail("kind", "bit_identical: hil-sim cannot replay the case's live faults");
  }
  for (const Mode m : c.modes) {
    if (t.ok() && !Evaluable(c.kind, m)) {
      t.Fail("kind", kind + " cannot be evaluated in mode " + ToString(m) +
                         " (give the check `modes` without it, or drop the check)");
    }
  }
  const auto w = ReadWindow(t, "window", duration, std::make_pair(0.0, duration));
  c.t0_s = w.first;
  c.t1_s = w.second;
  ReadBound(t, c);
  ReadKindKeys(t, c, duration, cs.file);
  t.RejectUnknown();
  if (!t.ok()) return std::nullopt;
  return c;
}

void ReadChecks(Table& root, Case& cs, const Edits& edits) {
  const double duration = cs.scenario.controller.run.duration_s;
  if (!root.Has("check")) root.Fail("check", "missing (required): at least one [[check]]");
  for (Table& t : root.Tables("check")) {
    if (!root.ok()) return;
    std::optional<Check> c = ReadCheck(t, cs, duration);
    if (!c) return;
    for (const Check& other : cs.checks) {
      if (other.name == c->name) t.Fail("name", "\"" + c->name + "\" names another check too");
    }
    if (c->kind == CheckKind::kRmsErrorRatio && root.ok()) {
      std::optional<toml::table> base = ReadScenarioTable(t, "against", c->against);
      if (!base) return;
      c->against_text = Edited(root, std::move(*base), edits, false);
      if (root.ok() && !LoadResolved(root, c->against_text, c->against)) return;
    }
    if (root.ok()) cs.checks.push_back(std::move(*c));
  }
}

// Live actions need a bus in every mode of the case.
void CheckLive(Table& root, Case& cs, const std::vector<Action>& actions) {
  for (const Action& a : actions) {
    if (!a.live) continue;
    if (cs.Runs(Mode::kSim)) {
      root.Fail(a.key + ".live",
                "a live FaultInject needs a bus: mode sim has none (drop "
                "sim from `modes`, or map the action onto the scenario)");
      return;
    }
  }
  cs.live_faults = LiveFaults(actions);
}

void FillCase(Table& root, Case& cs, const std::vector<ExtraOverride>& extra) {
  root.RejectUnknown({"name", "description", "scenario", "modes", "overrides", "action", "check"});
  cs.name =
      root.Has("name") ? root.Text("name") : std::filesystem::path(root.file()).stem().string();
  if (root.ok() && !GoodName(cs.name)) root.Fail("name", "letters, digits, '_', '-', '.' only");
  if (root.Has("description")) cs.description = root.Text("description");
  for (const std::string& m : root.StringList("modes", ModeNames(), "a mode")) {
    cs.modes.push_back(*ModeFromString(m));
  }
  cs.scenario_file = Resolve(cs.file, root.Text("scenario"));
  if (!root.ok()) return;
  std::optional<toml::table> base = ReadScenarioTable(root, "scenario", cs.scenario_file);
  if (!base) return;
  Edits edits;
  edits.extra = &extra;
  if (const toml::node* o = root.Node("overrides")) {
    edits.overrides = o->as_table();
    if (!edits.overrides) root.Fail("overrides", "must be a table of scenario keys");
  }
  for (Table& t : root.Tables("action")) {
    if (!root.ok()) return;
    if (std::optional<Action> a = ReadAction(t)) edits.actions.push_back(*a);
  }
  if (!root.ok()) return;
  CheckLive(root, cs, edits.actions);
  if (!root.ok()) return;
  cs.scenario_text = Edited(root, std::move(*base), edits, true);
  if (!root.ok()) return;
  std::optional<config::Scenario> s = LoadResolved(root, cs.scenario_text, cs.scenario_file);
  if (!s) return;
  cs.scenario = std::move(*s);
  ReadChecks(root, cs, edits);
}

}  // namespace

config::Loaded<Case> LoadCaseText(const std::string& text, const std::string& file,
                                  const std::vector<ExtraOverride>& extra) {
  return config::ReadText<Case>(text, file, [&](Table& root, Case& cs) {
    cs.file = file;
    FillCase(root, cs, extra);
  });
}

config::Loaded<Case> LoadCase(const std::string& path, const std::vector<ExtraOverride>& extra) {
  config::Loaded<Case> out;
  const std::optional<std::string> text = config::ReadSpecText(path, "test file", &out.error);
  if (!text) return out;
  return LoadCaseText(*text, path, extra);
}

config::Loaded<ExtraOverride> ParseExtraOverride(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size()) {
    return config::Loaded<ExtraOverride>::Fail(
        ConfigError{{"--set", arg, "must be KEY=VALUE (a dotted scenario key, a TOML value)"}});
  }
  ExtraOverride x{arg.substr(0, eq), arg.substr(eq + 1)};
  auto v = config::ParseText("v = " + x.value, "--set " + x.key);
  if (!v) return config::Loaded<ExtraOverride>::Fail(v.error);
  config::Loaded<ExtraOverride> out;
  out.value = std::move(x);
  return out;
}

}  // namespace hil::plant::test
