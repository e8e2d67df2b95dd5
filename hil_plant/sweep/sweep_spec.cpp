// Sweep specifications: parsing, checks and expansion (sweep_spec.hpp), on
// the TOML layer (common/config/toml_reader.hpp): the character guard, the
// getters' file/key/reason errors, unknown keys refused.
#include "hil_plant/sweep/sweep_spec.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <sstream>

#include "common/config/toml_reader.hpp"
#include "hil_plant/fmu/fmu_plant.hpp"
#include "hil_plant/sweep/sweep_table.hpp"

namespace hil::plant::sweep {
namespace {

// A run's scenario as TOML text, every table inline (`key = { ... }`), for
// the loader to read back. Not toml++'s formatter: its width estimate casts
// log10 of a float below 0.1 to size_t (undefined behaviour in toml++ 3.3.0).
// Floats are written in their shortest round-trip form, so the loader reads
// back the same bits.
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

/// The whole table, one `key = value` line per top-level key.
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



using config::ConfigError;
using config::Table;

struct AxisName {
  const char* name;
  AxisKind kind;
};
constexpr AxisName kAxisNames[] = {
    {"delta_min", AxisKind::kDeltaMin},
    {"delta_dwell_s", AxisKind::kDeltaDwell},
    {"inertia_ratio", AxisKind::kInertiaRatio},
    {"beta_ratio", AxisKind::kBetaRatio},
    {"g_scale", AxisKind::kGScale},
    {"control_rate_hz", AxisKind::kControlRate},
    {"command_latency_s", AxisKind::kCommandLatency},
    {"loss_share", AxisKind::kLossShare},
    {"viscous_ratio", AxisKind::kViscousRatio},
    {"coulomb_ratio", AxisKind::kCoulombRatio},
    {"g_shape", AxisKind::kGShape},
};

constexpr uint64_t kMaxRuns = 10'000'000;
constexpr uint64_t kMaxAxisCount = 1'000'000;

std::string Str(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// A count at `key` (required): a whole number in [1, kMaxAxisCount]; 0 on error.
uint64_t Count(Table& t, const std::string& key) {
  const double v = t.Whole(key, 1, static_cast<double>(kMaxAxisCount));
  return t.ok() ? static_cast<uint64_t>(v) : 0;
}

// The axis `name` of `t` names (once in the spec), or null after an error.
const AxisName* ReadAxisName(Table& t, const Spec& spec) {
  const toml::node* n = t.Node("name");
  if (!n || !n->is_string()) {
    t.Fail("name", "missing: one of " + Join(AxisNames()));
    return nullptr;
  }
  const std::string name = *n->value<std::string>();
  const auto* known = std::find_if(std::begin(kAxisNames), std::end(kAxisNames),
                                   [&](const AxisName& a) { return name == a.name; });
  if (known == std::end(kAxisNames)) {
    t.Fail("name", "unknown axis \"" + name + "\" (expected one of: " + Join(AxisNames()) + ")");
    return nullptr;
  }
  for (const Axis& other : spec.axes) {
    if (other.name == name) t.Fail("name", "axis \"" + name + "\" given twice");
  }
  return known;
}

// values = [...]: numbers, or restoring shapes for g_shape.
void ReadValues(Table& t, Axis& a) {
  t.RejectUnknown({"name", "values"});
  if (a.kind == AxisKind::kGShape) {
    a.labels = t.StringList("values", {"none", "linear", "sin", "saturating"}, "a restoring shape");
    for (std::size_t j = 0; j < a.labels.size(); ++j) a.values.push_back(static_cast<double>(j));
  } else {
    a.values = t.NumberList("values");
  }
  a.source = Axis::Source::kValues;
}

// from, to, count[, scale]: a linear or a log grid, its ends exactly as written.
void ReadGrid(Table& t, Axis& a) {
  t.RejectUnknown({"name", "from", "to", "count", "scale"});
  const double from = t.Number("from");
  const double to = t.Number("to");
  const uint64_t count = Count(t, "count");
  const std::string scale = t.String("scale", {"linear", "log"}, "linear");
  if (!t.ok()) return;
  if (scale == "log" && !(from > 0 && to > 0)) {
    t.Fail(from > 0 ? "to" : "from", "a log grid needs from > 0 and to > 0");
    return;
  }
  if (count == 1 && from != to) {
    t.Fail("count", "a grid of 1 point needs from = to (or use values = [...])");
    return;
  }
  // Linear: (from·(n−1−j) + to·j)/(n−1); log: from·(to/from)^(j/(n−1)). Both
  // land on round values where they should (0.05..1 by 20 holds 0.5; 0.25..4
  // by 25 holds 0.5, 1, 2).
  const double n1 = static_cast<double>(count - 1);
  for (uint64_t j = 0; j < count; ++j) {
    const double jd = static_cast<double>(j);
    a.values.push_back(count == 1       ? from
                       : scale == "log" ? from * std::pow(to / from, jd / n1)
                                        : (from * (n1 - jd) + to * jd) / n1);
  }
  a.values.front() = from;
  a.values.back() = to;
  a.source = Axis::Source::kGrid;
}

// distribution = "uniform" (min, max) or "normal" (mean, sd[, min, max]), samples.
void ReadDistribution(Table& t, Axis& a) {
  const toml::node* n = t.Node("distribution");
  const std::string d = n ? n->value<std::string>().value_or("") : "";
  if (d == "uniform") {
    t.RejectUnknown({"name", "distribution", "min", "max", "samples"});
    a.a = t.Number("min");
    a.b = t.Number("max");
    if (!(a.a < a.b)) t.Fail("max", "must be greater than min");
    a.source = Axis::Source::kUniform;
  } else if (d == "normal") {
    t.RejectUnknown({"name", "distribution", "mean", "sd", "min", "max", "samples"});
    a.a = t.Number("mean");
    a.b = t.Number("sd");
    if (!(a.b > 0)) t.Fail("sd", "must be > 0");
    a.lo = t.Number("min", a.lo);
    a.hi = t.Number("max", a.hi);
    if (!(a.lo < a.hi)) t.Fail("max", "must be greater than min");
    if (!(a.lo <= a.a && a.a <= a.hi)) t.Fail("mean", "must lie within [min, max]");
    a.source = Axis::Source::kNormal;
  } else {
    t.Fail("distribution", "must be \"uniform\" (min, max) or \"normal\" (mean, sd[, min, max])");
    return;
  }
  a.count = Count(t, "samples");
}

// One [[axis]] table: its name and exactly one source of values.
void ReadAxis(Table& t, Spec& spec) {
  const AxisName* known = ReadAxisName(t, spec);
  if (!known || !t.ok()) return;
  Axis a;
  a.name = known->name;
  a.kind = known->kind;
  const bool has_values = t.Has("values");
  const bool has_grid = t.Has("from") || t.Has("to") || t.Has("count");
  const bool has_dist = t.Has("distribution");
  if (int(has_values) + int(has_grid) + int(has_dist) != 1) {
    t.Fail("name", "axis \"" + a.name +
                       "\": give exactly one of values = [...], from/to/count, or distribution");
    return;
  }
  if (has_values) {
    ReadValues(t, a);
  } else if (a.kind == AxisKind::kGShape) {
    t.Fail("name", "g_shape takes values = [\"sin\", \"linear\", ...] only");
  } else if (has_grid) {
    ReadGrid(t, a);
  } else {
    ReadDistribution(t, a);
  }
  if (!t.ok()) return;
  if (a.count == 0) a.count = a.values.size();
  spec.axes.push_back(std::move(a));
}

std::string Folder(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

std::string Resolve(const std::string& spec_file, const std::string& p) {
  if (!p.empty() && p[0] == '/') return p;
  return Folder(spec_file) + p;
}

// controllers = [...] (optional): each once.
std::vector<std::string> ReadControllers(Table& root) {
  if (!root.Has("controllers")) return {};
  const std::vector<std::string> listed = root.StringList("controllers", {"spsd", "z00", "pd"});
  for (std::size_t j = 1; j < listed.size(); ++j) {
    if (std::find(listed.begin(), listed.begin() + j, listed[j]) != listed.begin() + j) {
      root.Fail("controllers[" + std::to_string(j) + "]", "\"" + listed[j] + "\" listed twice");
    }
  }
  return listed;
}

// The base scenario of `file`, named `key` in errors, with its controller's kind.
std::optional<std::string> BaseKind(Table& root, const std::string& key, const std::string& file) {
  auto loaded = config::LoadScenario(file);
  if (!loaded) {
    root.Fail(key, "cannot use \"" + file + "\": " + loaded.error.Message());
    return std::nullopt;
  }
  // An FMU plant is opened once here, so that a bad FMU stops the spec, not each run.
  if (auto fmu = fmu::OpenScenarioPlant(*loaded.value, 1.0); !fmu) {
    root.Fail(key, "cannot use \"" + file + "\": " + fmu.error.Message());
    return std::nullopt;
  }
  return std::string(control::ToString(loaded.value->controller.kind));
}

// base = FILE: one scenario, one controller.
void ReadOneBase(Table& root, std::vector<std::string> listed, Spec& spec) {
  const std::string file = Resolve(spec.file, *root.Node("base")->value<std::string>());
  const auto kind = BaseKind(root, "base", file);
  if (!kind) return;
  if (listed.empty()) listed.push_back(*kind);
  if (listed.size() != 1 || listed[0] != *kind) {
    root.Fail("controllers", "base \"" + file + "\" is one scenario (controller.kind = \"" + *kind +
                                 "\"); to compare controllers give base = { spsd = FILE, z00 = "
                                 "FILE, pd = FILE }");
    return;
  }
  spec.controllers = listed;
  spec.base_files = {file};
}

// base = { spsd = FILE, z00 = FILE, pd = FILE }: one scenario per controller.
void ReadBaseTable(Table& root, std::vector<std::string> listed, Spec& spec) {
  Table bt = root.Sub("base", true);
  bt.RejectUnknown({"spsd", "z00", "pd"});
  if (listed.empty()) {
    for (const char* k : {"spsd", "z00", "pd"}) {
      if (bt.Has(k)) listed.push_back(k);
    }
  }
  if (listed.empty()) root.Fail("base", "empty: name a scenario for at least one controller");
  for (const std::string& c : listed) {
    if (!bt.Has(c)) {
      bt.Fail(c, "missing: controllers lists \"" + c + "\" (a scenario file)");
      return;
    }
    const std::string file = Resolve(spec.file, bt.Text(c));
    const auto kind = root.ok() ? BaseKind(root, "base." + c, file) : std::nullopt;
    if (!kind) return;
    if (*kind != c) {
      bt.Fail(c, "\"" + file + "\" has controller.kind = \"" + *kind + "\"");
      return;
    }
    spec.base_files.push_back(file);
  }
  spec.controllers = listed;
}

void ReadBase(Table& root, Spec& spec) {
  const std::vector<std::string> listed = ReadControllers(root);
  if (!root.ok()) return;
  const toml::node* base = root.Node("base");
  if (!base) {
    root.Fail("base",
              "missing: the base scenario file (or { spsd = FILE, z00 = FILE, pd = FILE })");
  } else if (base->is_string()) {
    ReadOneBase(root, listed, spec);
  } else if (base->is_table()) {
    ReadBaseTable(root, listed, spec);
  } else {
    root.Fail("base", "must be a scenario file or a table { spsd = FILE, z00 = FILE, pd = FILE }");
  }
}

// duration_s, seed, metrics (all optional).
void ReadSettings(Table& root, Spec& spec) {
  if (root.Has("duration_s")) {
    spec.duration_s = root.Number("duration_s");
    if (!(*spec.duration_s > 0)) root.Fail("duration_s", "must be > 0 s");
  }
  if (root.Has("seed")) {
    spec.seed = static_cast<uint64_t>(root.Whole("seed", 0, 9007199254740992.0));
  }
  const std::vector<std::string> names = MetricNames();
  const std::vector<std::string> metrics =
      root.ok() && root.Has("metrics") ? root.StringList("metrics", {}) : names;
  for (std::size_t j = 0; j < metrics.size() && root.ok(); ++j) {
    if (std::find(names.begin(), names.end(), metrics[j]) == names.end()) {
      root.Fail("metrics[" + std::to_string(j) + "]",
                "unknown metric (expected one of: " + Join(names) + ")");
    }
  }
  spec.metrics = metrics.empty() ? names : metrics;
}

void FillSpec(Table& root, Spec& spec) {
  spec.file = root.file();
  root.RejectUnknown({"base", "controllers", "duration_s", "seed", "metrics", "axis"});
  if (root.ok()) ReadBase(root, spec);
  if (root.ok()) ReadSettings(root, spec);
  if (root.ok() && root.Has("axis") && !root.Node("axis")->is_array()) {
    root.Fail("axis", "must be [[axis]] tables");
  }
  if (root.ok()) {
    for (Table& t : root.Tables("axis")) {
      if (root.ok()) ReadAxis(t, spec);
    }
  }
  if (!root.ok()) return;
  double points = 1;
  for (const Axis& a : spec.axes) points *= static_cast<double>(a.count);
  const double runs = points * static_cast<double>(spec.controllers.size());
  if (runs > static_cast<double>(kMaxRuns)) {
    root.Fail("axis", "the axes expand to " + Str(runs) + " runs (at most " +
                          std::to_string(kMaxRuns) + ")");
  }
  spec.points = static_cast<uint64_t>(points);
}

config::Loaded<Spec> Parse(const std::string& text, const std::string& file) {
  return config::ReadText<Spec>(text, file, FillSpec);
}

uint64_t Mix(uint64_t x) {  // splitmix64's finalizer
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A uniform number in (0, 1) from (seed, axis, point, draw).
double Uniform(uint64_t seed, uint64_t axis, uint64_t point, uint64_t draw) {
  const uint64_t h = Mix(Mix(Mix(Mix(seed) ^ axis) ^ point) ^ draw);
  return (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;
}

}  // namespace

std::vector<std::string> AxisNames() {
  std::vector<std::string> v;
  for (const auto& n : kAxisNames) v.emplace_back(n.name);
  return v;
}

uint64_t PointSeed(uint64_t seed, uint64_t point) {
  return Mix(Mix(seed ^ 0x5EEDull) ^ point) >> 11;
}

double AxisValue(const Spec& spec, std::size_t axis_index, uint64_t point) {
  // The digit of this axis in the point's mixed radix (last axis fastest).
  uint64_t rest = point;
  uint64_t digit = 0;
  for (std::size_t i = spec.axes.size(); i-- > 0;) {
    digit = rest % spec.axes[i].count;
    rest /= spec.axes[i].count;
    if (i == axis_index) break;
  }
  const Axis& a = spec.axes[axis_index];
  switch (a.source) {
    case Axis::Source::kValues:
    case Axis::Source::kGrid:
      return a.values[digit];
    case Axis::Source::kUniform:
      return a.a + (a.b - a.a) * Uniform(spec.seed, axis_index, point, 0);
    case Axis::Source::kNormal: {
      // Box-Muller; a draw outside [min, max] is redrawn (draws 2k, 2k+1).
      constexpr double kTwoPi = 6.283185307179586;
      for (uint64_t k = 0; k < 64; ++k) {
        const double u1 = Uniform(spec.seed, axis_index, point, 2 * k);
        const double u2 = Uniform(spec.seed, axis_index, point, 2 * k + 1);
        const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
        const double v = a.a + a.b * z;
        if (v >= a.lo && v <= a.hi) return v;
      }
      return a.a;  // 64 redraws outside: the window is far in a tail; the mean
    }
  }
  return 0.0;
}

std::string AxisCell(const Spec& spec, std::size_t axis_index, uint64_t point) {
  const double v = AxisValue(spec, axis_index, point);
  const Axis& a = spec.axes[axis_index];
  if (a.kind == AxisKind::kGShape) return a.labels[static_cast<std::size_t>(v)];
  return Str(v);
}

config::Loaded<Spec> LoadSpec(const std::string& path) {
  config::Loaded<Spec> out;
  const std::optional<std::string> text = config::ReadSpecText(path, "sweep spec", &out.error);
  if (!text) return out;
  return Parse(*text, path);
}

config::Loaded<Spec> LoadSpecText(const std::string& text, const std::string& file) {
  return Parse(text, file);
}

namespace {

// The values of a base scenario the axes scale.
struct BaseValues {
  double inertia = 0, known_beta = 0, alpha = 0, viscous = 0, coulomb = 0, delta_low = 1;
  std::size_t low_segment = 0;  // first segment at the lowest Δ
};

bool HasAxis(const Spec& s, AxisKind k) {
  return std::any_of(s.axes.begin(), s.axes.end(), [k](const Axis& a) { return a.kind == k; });
}

double NumberAt(const toml::table& t, const char* key) { return *t.get(key)->value<double>(); }

// What the delta axes need of the base `file` (named `key`): a [fault]
// schedule dropping below 1, and for delta_dwell_s a segment after its lowest.
std::optional<ConfigError> ReadDeltaBase(const Spec& spec, const std::string& key,
                                         const std::string& file, const toml::table& base,
                                         BaseValues& b) {
  const toml::array* sched = base.at_path("fault.schedule").as_array();
  double low = 1.0;
  for (std::size_t i = 0; sched && i < sched->size(); ++i) {
    const auto* seg = sched->get(i)->as_table();
    const auto d = seg && seg->get("delta") ? seg->get("delta")->value<double>() : std::nullopt;
    if (d && *d < low) low = *d, b.low_segment = i;
  }
  if (!sched || !(low < 1.0)) {
    return ConfigError{spec.file, key,
                       "delta_min / delta_dwell_s: \"" + file +
                           "\" has no [fault] schedule that drops below 1 (nothing to scale)"};
  }
  b.delta_low = low;
  if (HasAxis(spec, AxisKind::kDeltaDwell) && b.low_segment + 1 >= sched->size()) {
    return ConfigError{spec.file, key,
                       "delta_dwell_s: the lowest segment of \"" + file +
                           "\"'s schedule is its last (it lasts to the end of the run)"};
  }
  return std::nullopt;
}

// The base scenario `file` (controller `c` of the spec): its values, and
// whether it has what the spec's axes need.
std::optional<ConfigError> ReadBaseValues(const Spec& spec, std::size_t c, const toml::table& base,
                                          BaseValues& b) {
  const std::string& file = spec.base_files[c];
  auto loaded = config::LoadScenario(file);
  if (!loaded) return loaded.error;
  const config::Scenario& s = *loaded.value;
  b.inertia = s.plant.params.inertia_kg_m2;
  b.known_beta = s.controller.spsd.beta;
  if (s.controller.kind == control::ControllerKind::kZ00) b.known_beta = s.controller.z00.beta;
  if (s.controller.kind == control::ControllerKind::kPd) b.known_beta = s.controller.pd.beta;
  b.alpha = s.plant.params.alpha_Nm;
  b.viscous = s.plant.params.viscous_Nm_s_rad;
  b.coulomb = s.plant.params.coulomb_Nm;
  const std::string key = "base." + spec.controllers[c];
  if (HasAxis(spec, AxisKind::kGScale) && !(b.alpha > 0)) {
    return ConfigError{spec.file, key,
                       "g_scale: \"" + file + "\" has no restoring term (plant.alpha_Nm = 0)"};
  }
  if (HasAxis(spec, AxisKind::kDeltaMin) || HasAxis(spec, AxisKind::kDeltaDwell)) {
    return ReadDeltaBase(spec, key, file, base, b);
  }
  return std::nullopt;
}

toml::table& SubTable(toml::table& t, const char* name) {
  if (!t.get_as<toml::table>(name)) t.insert_or_assign(name, toml::table{});
  return *t.get_as<toml::table>(name);
}

// delta_min = x: the lowest segment lands on x exactly, the others' dips scaled
// with it; rounding never moves another below it.
void ApplyDeltaMin(toml::table& t, const BaseValues& b, double x) {
  toml::array& sched = *SubTable(t, "fault").get_as<toml::array>("schedule");
  for (auto& n : sched) {
    toml::table& seg = *n.as_table();
    const double d = NumberAt(seg, "delta");
    const double v = d == b.delta_low ? x : 1.0 - (1.0 - d) * (1.0 - x) / (1.0 - b.delta_low);
    seg.insert_or_assign("delta", std::min(1.0, std::max(x, v)));
  }
  SubTable(t, "fault").insert_or_assign("delta_min", x);
}

// delta_dwell_s = x: the segments after the lowest one shift so that it lasts x.
void ApplyDeltaDwell(toml::table& t, const BaseValues& b, double x) {
  toml::table& fault = SubTable(t, "fault");
  toml::array& sched = *fault.get_as<toml::array>("schedule");
  auto time = [&sched](std::size_t j) { return NumberAt(*sched.get(j)->as_table(), "t_s"); };
  const double shift = x - (time(b.low_segment + 1) - time(b.low_segment));
  for (std::size_t j = b.low_segment + 1; j < sched.size(); ++j) {
    sched.get(j)->as_table()->insert_or_assign("t_s", time(j) + shift);
  }
  const toml::node* dwell = fault.get("min_dwell_s");
  if (dwell && dwell->value<double>() && *dwell->value<double>() > x) {
    fault.insert_or_assign("min_dwell_s", x);
  }
}

// control_rate_hz = x, the log rate lowered to it when above.
void ApplyControlRate(toml::table& t, double x) {
  toml::table& run = SubTable(t, "run");
  run.insert_or_assign("control_rate_hz", x);
  const toml::node* log = run.get("log_rate_hz");
  if (log && log->value<double>() && *log->value<double>() > x) {
    run.insert_or_assign("log_rate_hz", x);
  }
}

// The axes that write one [plant] value: the base's value times x.
struct PlantScale {
  AxisKind kind;
  const char* key;
  double BaseValues::*base;
};
constexpr PlantScale kPlantScales[] = {
    {AxisKind::kInertiaRatio, "inertia_kg_m2", &BaseValues::inertia},
    {AxisKind::kBetaRatio, "beta_s_rad", &BaseValues::known_beta},
    {AxisKind::kGScale, "alpha_Nm", &BaseValues::alpha},
    {AxisKind::kViscousRatio, "viscous_Nm_s_rad", &BaseValues::viscous},
    {AxisKind::kCoulombRatio, "coulomb_Nm", &BaseValues::coulomb},
};

// Axis `a`'s value x written into the base scenario's table `t`.
void ApplyAxis(toml::table& t, const BaseValues& b, const Axis& a, double x) {
  switch (a.kind) {
    case AxisKind::kDeltaMin:
      return ApplyDeltaMin(t, b, x);
    case AxisKind::kDeltaDwell:
      return ApplyDeltaDwell(t, b, x);
    case AxisKind::kInertiaRatio:
    case AxisKind::kBetaRatio:
    case AxisKind::kGScale:
    case AxisKind::kViscousRatio:
    case AxisKind::kCoulombRatio:
      for (const PlantScale& p : kPlantScales) {
        if (p.kind == a.kind) SubTable(t, "plant").insert_or_assign(p.key, b.*p.base * x);
      }
      return;
    case AxisKind::kControlRate:
      return ApplyControlRate(t, x);
    case AxisKind::kCommandLatency:
      SubTable(t, "run").insert_or_assign("command_latency_s", x);
      return;
    case AxisKind::kGShape:
      SubTable(t, "plant").insert_or_assign("restoring", a.labels[static_cast<std::size_t>(x)]);
      return;
    case AxisKind::kLossShare:
      SubTable(SubTable(t, "fault"), "bus").insert_or_assign("loss_share", x);
      return;
  }
}

}  // namespace

// The bases' TOML and the values the axes scale.
struct Expander::Bases {
  struct One {
    toml::table table;
    BaseValues values;
  };
  std::vector<One> bases;
};

Expander::Expander(Spec spec, std::unique_ptr<Bases> bases)
    : spec_(std::move(spec)), bases_(std::move(bases)) {}
Expander::~Expander() = default;

config::Loaded<std::shared_ptr<const Expander>> Expander::Make(const Spec& spec) {
  config::Loaded<std::shared_ptr<const Expander>> out;
  auto bases = std::make_unique<Bases>();
  for (std::size_t c = 0; c < spec.base_files.size(); ++c) {
    const std::string& file = spec.base_files[c];
    std::optional<std::string> text = config::ReadSpecText(file, "scenario file", &out.error);
    if (!text) return out;
    config::Loaded<toml::table> parsed = config::ParseText(*text, file);
    if (!parsed) {
      out.error = parsed.error;
      return out;
    }
    Bases::One b;
    b.table = std::move(*parsed.value);
    if (auto e = ReadBaseValues(spec, c, b.table, b.values)) {
      out.error = *e;
      return out;
    }
    bases->bases.push_back(std::move(b));
  }
  out.value = std::shared_ptr<const Expander>(new Expander(spec, std::move(bases)));
  return out;
}

config::Loaded<RunPlan> Expander::Plan(uint64_t index) const {
  config::Loaded<RunPlan> out;
  RunPlan p;
  p.index = index;
  p.point = index / spec_.controllers.size();
  p.controller = static_cast<std::size_t>(index % spec_.controllers.size());
  p.seed = PointSeed(spec_.seed, p.point);
  const Bases::One& b = bases_->bases[p.controller];
  toml::table t = b.table;
  std::string what = "sweep run " + std::to_string(index) + ", " + spec_.controllers[p.controller];
  if (spec_.duration_s) SubTable(t, "run").insert_or_assign("duration_s", *spec_.duration_s);
  for (std::size_t i = 0; i < spec_.axes.size(); ++i) {
    const double x = AxisValue(spec_, i, p.point);
    p.axis_values.push_back(x);
    what += ", " + spec_.axes[i].name + " = " + AxisCell(spec_, i, p.point);
    ApplyAxis(t, b.values, spec_.axes[i], x);
  }
  // The point's seed drives the seeded fault stage, if the run has one.
  if (toml::table* fault = t.get_as<toml::table>("fault")) {
    if (toml::table* bus = fault->get_as<toml::table>("bus")) {
      bus->insert_or_assign("seed", static_cast<int64_t>(p.seed));
    }
  }
  auto loaded = config::LoadScenarioText(TomlText(t), spec_.base_files[p.controller]);
  if (!loaded) {
    out.error = loaded.error;
    out.error.file += " (" + what + ")";
    return out;
  }
  p.scenario = std::move(*loaded.value);
  out.value = std::move(p);
  return out;
}

}  // namespace hil::plant::sweep
