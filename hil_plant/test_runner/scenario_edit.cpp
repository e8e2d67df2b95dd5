// Overrides and actions written into a scenario's TOML (scenario_edit.hpp).
#include "hil_plant/test_runner/scenario_edit.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace hil::plant::test {
namespace {

using config::Table;

struct ActionName {
  const char* name;
  ActionKind kind;
};
constexpr ActionName kActionNames[] = {
    {"delta", ActionKind::kDelta},
    {"delta_clear", ActionKind::kDeltaClear},
    {"link_loss", ActionKind::kLinkLoss},
    {"sensor_nan", ActionKind::kSensorNan},
    {"sensor_stuck", ActionKind::kSensorStuck},
    {"sensor_spike", ActionKind::kSensorSpike},
};

toml::table& Sub(toml::table& t, const char* name) {
  if (!t.get_as<toml::table>(name)) t.insert_or_assign(name, toml::table{});
  return *t.get_as<toml::table>(name);
}

void Overrides(toml::table& scenario, const toml::table& o, const std::string& prefix,
               const Table& errors) {
  for (const auto& [k, v] : o) {
    if (!errors.ok()) return;
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const toml::table* sub = v.as_table();
    if (sub && !sub->is_inline()) {
      Overrides(scenario, *sub, key, errors);
      continue;
    }
    if (const std::string why = SetDotted(scenario, key, v); !why.empty()) {
      errors.Fail("overrides." + key, why);
    }
  }
}

// Δ(t) of a schedule given as (t_s, delta) segments, sorted (1 before the first).
double DeltaAt(const std::vector<std::pair<double, double>>& segs, double t) {
  double d = 1.0;
  for (const auto& [ts, delta] : segs) {
    if (ts <= t) d = delta;
  }
  return d;
}

std::vector<std::pair<double, double>> BaseSchedule(const toml::table& scenario) {
  std::vector<std::pair<double, double>> segs;
  const toml::array* sched = scenario.at_path("fault.schedule").as_array();
  for (std::size_t i = 0; sched && i < sched->size(); ++i) {
    const toml::table* seg = sched->get(i)->as_table();
    if (!seg) continue;
    const auto t = seg->get("t_s") ? seg->get("t_s")->value<double>() : std::nullopt;
    const auto d = seg->get("delta") ? seg->get("delta")->value<double>() : std::nullopt;
    if (t && d) segs.emplace_back(*t, *d);
  }
  std::stable_sort(segs.begin(), segs.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  return segs;
}

// The Δ actions folded into the scenario's schedule: at each breakpoint
// (the schedule's and the actions'), the override in force or the schedule.
void ApplyDeltaActions(toml::table& scenario, const std::vector<Action>& actions) {
  struct Event {
    double t;
    std::optional<double> delta;  // none: back to the schedule
  };
  std::vector<Event> events;
  for (const Action& a : actions) {
    if (a.live) continue;
    if (a.kind == ActionKind::kDelta) {
      events.push_back({a.at_s, a.value});
      if (a.until_s) events.push_back({*a.until_s, std::nullopt});
    } else if (a.kind == ActionKind::kDeltaClear) {
      events.push_back({a.at_s, std::nullopt});
    }
  }
  if (events.empty()) return;
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.t < b.t; });
  const auto base = BaseSchedule(scenario);
  std::vector<double> points{0.0};
  for (const auto& s : base) points.push_back(s.first);
  for (const Event& e : events) points.push_back(e.t);
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  toml::array sched;
  double last = std::nan("");
  for (const double t : points) {
    std::optional<double> ovr;
    for (const Event& e : events) {
      if (e.t <= t) ovr = e.delta;
    }
    const double d = ovr ? *ovr : DeltaAt(base, t);
    if (d == last) continue;
    toml::table seg;
    seg.insert_or_assign("t_s", t);
    seg.insert_or_assign("delta", d);
    sched.push_back(std::move(seg));
    last = d;
  }
  Sub(scenario, "fault").insert_or_assign("schedule", std::move(sched));
}

// A window action [at_s, until_s) onto two keys of `table` (start, length).
void SetWindow(toml::table& table, const Action& a, const char* from_key, const char* len_key) {
  table.insert_or_assign(from_key, a.at_s);
  table.insert_or_assign(len_key, *a.until_s - a.at_s);
}

// One fault-stage action; the reason it cannot be mapped, or "".
std::string ApplyStageAction(toml::table& scenario, const Action& a, double duration_s) {
  toml::table& fault = Sub(scenario, "fault");
  switch (a.kind) {
    case ActionKind::kLinkLoss:
      if (a.value == 1.0) {
        SetWindow(Sub(fault, "bus"), a, "outage_start_s", "outage_s");
        return "";
      }
      if (a.at_s == 0.0 && (!a.until_s || *a.until_s >= duration_s)) {
        Sub(fault, "bus").insert_or_assign("loss_share", a.value);
        return "";
      }
      return "a loss share below 1 holds for the whole run (at_s = 0, no until_s): the fault "
             "stage's random loss has no window; share = 1 over a window is an outage";
    case ActionKind::kSensorNan:
      SetWindow(Sub(fault, "sensor"), a, "nan_from_s", "nan_s");
      return "";
    case ActionKind::kSensorStuck:
      SetWindow(Sub(fault, "sensor"), a, "stuck_from_s", "stuck_s");
      return "";
    case ActionKind::kSensorSpike:
      Sub(fault, "sensor").insert_or_assign("spike_at_s", a.at_s);
      Sub(fault, "sensor").insert_or_assign("spike_rad", a.value);
      return "";
    case ActionKind::kDelta:
    case ActionKind::kDeltaClear:
      return "";
  }
  return "";
}

// The value key an action kind needs ("" when none) and its range.
struct ValueRule {
  const char* key;
  double lo, hi;
};
ValueRule ValueOf(ActionKind k) {
  switch (k) {
    case ActionKind::kDelta:
      return {"delta", 1e-6, 1.0};
    case ActionKind::kLinkLoss:
      return {"share", 0.0, 1.0};
    case ActionKind::kSensorSpike:
      return {"spike_rad", -100.0, 100.0};
    default:
      return {"", 0, 0};
  }
}

bool NeedsUntil(ActionKind k) {
  return k == ActionKind::kSensorNan || k == ActionKind::kSensorStuck;
}

}  // namespace

std::vector<std::string> SplitAt(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == sep) {
      parts.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  return parts;
}

std::vector<std::string> ActionKindNames() {
  std::vector<std::string> v;
  for (const auto& n : kActionNames) v.emplace_back(n.name);
  return v;
}

std::string SetDotted(toml::table& scenario, const std::string& key, const toml::node& value) {
  const std::vector<std::string> parts = SplitAt(key, '.');
  toml::table* t = &scenario;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (parts[i].empty()) return "an empty part in the key";
    toml::node* n = t->get(parts[i]);
    if (n && !n->is_table()) return "\"" + parts[i] + "\" is not a table in the scenario";
    t = &Sub(*t, parts[i].c_str());
  }
  if (parts.back().empty()) return "an empty part in the key";
  value.visit([&](const auto& v) { t->insert_or_assign(parts.back(), v); });
  return "";
}

void ApplyOverrides(toml::table& scenario, const toml::table& o, const Table& errors) {
  Overrides(scenario, o, "", errors);
}

std::optional<Action> ReadAction(Table& t) {
  Action a;
  a.key = t.Key("");
  a.key.pop_back();  // "action[i]." -> "action[i]"
  const std::string kind = t.String("kind", ActionKindNames());
  for (const auto& n : kActionNames) {
    if (kind == n.name) a.kind = n.kind;
  }
  a.at_s = t.NonNegative("at_s");
  const bool until_allowed =
      a.kind != ActionKind::kDeltaClear && a.kind != ActionKind::kSensorSpike;
  if (t.Has("until_s") && !until_allowed) t.Fail("until_s", "not for kind " + kind);
  if (until_allowed && t.Has("until_s")) a.until_s = t.Positive("until_s");
  if (NeedsUntil(a.kind) && !a.until_s) t.Fail("until_s", "missing (required for " + kind + ")");
  if (a.until_s && !(*a.until_s > a.at_s)) t.Fail("until_s", "must be after at_s");
  if (const toml::node* live = t.Node("live")) {
    const bool may = a.kind == ActionKind::kDelta || a.kind == ActionKind::kLinkLoss;
    if (!live->is_boolean())
      t.Fail("live", "must be true or false");
    else if (!may && live->value<bool>().value_or(false))
      t.Fail("live", "only for delta and link_loss");
    a.live = live->value<bool>().value_or(false);
  }
  const ValueRule rule = ValueOf(a.kind);
  if (*rule.key != '\0') a.value = t.InRange(rule.key, rule.lo, rule.hi);
  if (a.kind == ActionKind::kLinkLoss && a.value == 1.0 && !a.until_s && !a.live) {
    t.Fail("until_s", "missing (share = 1 is an outage: it needs its end)");
  }
  t.RejectUnknown();
  if (!t.ok()) return std::nullopt;
  return a;
}

std::vector<std::string> LiveFaults(const std::vector<Action>& actions) {
  std::vector<std::string> out;
  for (const Action& a : actions) {
    if (!a.live) continue;
    const std::string value = Table::Str(a.value);
    out.push_back(Table::Str(a.at_s) + ":" +
                  (a.kind == ActionKind::kLinkLoss ? "--loss " + value : value));
    if (a.until_s) out.push_back(Table::Str(*a.until_s) + ":--clear");
  }
  return out;
}

void ApplyActions(toml::table& scenario, const std::vector<Action>& actions, double duration_s,
                  const Table& errors) {
  std::vector<ActionKind> seen;
  for (const Action& a : actions) {
    if (a.at_s > duration_s || (a.until_s && *a.until_s > duration_s)) {
      errors.Fail(a.key, "past the run's duration (" + Table::Str(duration_s) + " s)");
      return;
    }
    if (a.live) {
      if (!(a.at_s < duration_s) || (a.until_s && !(*a.until_s < duration_s))) {
        errors.Fail(a.key, "a live fault is sent before the run's end (" + Table::Str(duration_s) +
                               " s): at_s, until_s below it");
        return;
      }
      continue;
    }
    const bool windowed = a.kind != ActionKind::kDelta && a.kind != ActionKind::kDeltaClear;
    if (windowed && std::find(seen.begin(), seen.end(), a.kind) != seen.end()) {
      errors.Fail(a.key, "one action of this kind per case (the fault stage has one such window)");
      return;
    }
    seen.push_back(a.kind);
    if (const std::string why = ApplyStageAction(scenario, a, duration_s); !why.empty()) {
      errors.Fail(a.key, why);
      return;
    }
  }
  ApplyDeltaActions(scenario, actions);
}

}  // namespace hil::plant::test
