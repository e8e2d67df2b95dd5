// Sweep specifications: parsing, checks and expansion (sweep_spec.hpp).
#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#include "hil_plant/sweep/sweep_spec.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "hil_plant/sweep/sweep_table.hpp"

namespace hil::plant::sweep {
namespace {

using config::ConfigError;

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

// The first error of a spec (later checks are skipped once one is set).
struct Errors {
  std::string file;
  std::optional<ConfigError> first;
  void Fail(const std::string& key, const std::string& reason) {
    if (!first) first = ConfigError{file, key, reason};
  }
  [[nodiscard]] bool ok() const { return !first; }
};

std::optional<double> Number(const toml::node* n) {
  if (!n) return std::nullopt;
  if (auto d = n->as_floating_point()) return d->get();
  if (auto i = n->as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

// A number at `key` of `t`: required, finite; nullopt (and an error) otherwise.
std::optional<double> NeedNumber(const toml::table& t, const std::string& key,
                                 const std::string& path, Errors& e) {
  const toml::node* n = t.get(key);
  if (!n) {
    e.Fail(path + key, "missing");
    return std::nullopt;
  }
  auto v = Number(n);
  if (!v || !std::isfinite(*v)) {
    e.Fail(path + key, "must be a finite number");
    return std::nullopt;
  }
  return v;
}

std::optional<uint64_t> Count(const toml::table& t, const std::string& key,
                              const std::string& path, Errors& e) {
  const auto v = NeedNumber(t, key, path, e);
  if (!v) return std::nullopt;
  if (*v != std::floor(*v) || *v < 1 || *v > static_cast<double>(kMaxAxisCount)) {
    e.Fail(path + key, "must be a whole number in [1, " + std::to_string(kMaxAxisCount) + "]");
    return std::nullopt;
  }
  return static_cast<uint64_t>(*v);
}

void RejectUnknown(const toml::table& t, const std::set<std::string>& known,
                   const std::string& path, Errors& e) {
  for (const auto& [k, v] : t) {
    (void)v;
    if (!known.count(std::string(k.str()))) e.Fail(path + std::string(k.str()), "unknown key");
  }
}

void ReadAxis(const toml::table& t, std::size_t i, Spec& spec, Errors& e) {
  const std::string path = "axis[" + std::to_string(i) + "].";
  Axis a;
  const auto* name = t.get_as<std::string>("name");
  if (!name) {
    e.Fail(path + "name", "missing: one of " + Join(AxisNames()));
    return;
  }
  a.name = name->get();
  const auto* known = std::find_if(std::begin(kAxisNames), std::end(kAxisNames),
                                   [&](const AxisName& n) { return a.name == n.name; });
  if (known == std::end(kAxisNames)) {
    e.Fail(path + "name", "unknown axis \"" + a.name + "\" (expected one of: " +
                              Join(AxisNames()) + ")");
    return;
  }
  a.kind = known->kind;
  for (const Axis& other : spec.axes) {
    if (other.name == a.name) e.Fail(path + "name", "axis \"" + a.name + "\" given twice");
  }
  const bool has_values = t.contains("values");
  const bool has_grid = t.contains("from") || t.contains("to") || t.contains("count");
  const bool has_dist = t.contains("distribution");
  if (int(has_values) + int(has_grid) + int(has_dist) != 1) {
    e.Fail(path + "name", "axis \"" + a.name +
                              "\": give exactly one of values = [...], from/to/count, or "
                              "distribution");
    return;
  }
  if (has_values) {
    RejectUnknown(t, {"name", "values"}, path, e);
    const toml::array* arr = t.get_as<toml::array>("values");
    if (!arr) {
      e.Fail(path + "values", "must be an array of numbers");
      return;
    }
    if (arr->empty()) {
      e.Fail(path + "values", "empty: an axis needs at least one value");
      return;
    }
    for (std::size_t j = 0; a.kind == AxisKind::kGShape && j < arr->size(); ++j) {
      const auto v = arr->get(j)->value<std::string>();
      if (!v || !arr->get(j)->is_string()) {
        e.Fail(path + "values[" + std::to_string(j) + "]",
               "must be a restoring shape (\"none\", \"linear\", \"sin\", \"saturating\")");
        return;
      }
      a.labels.push_back(*v);
      a.values.push_back(static_cast<double>(j));
    }
    for (std::size_t j = 0; a.kind != AxisKind::kGShape && j < arr->size(); ++j) {
      const auto v = Number(arr->get(j));
      if (!v || !std::isfinite(*v)) {
        e.Fail(path + "values[" + std::to_string(j) + "]", "must be a finite number");
        return;
      }
      a.values.push_back(*v);
    }
    a.source = Axis::Source::kValues;
  } else if (a.kind == AxisKind::kGShape) {
    e.Fail(path + "name", "g_shape takes values = [\"sin\", \"linear\", ...] only");
    return;
  } else if (has_grid) {
    RejectUnknown(t, {"name", "from", "to", "count", "scale"}, path, e);
    const auto from = NeedNumber(t, "from", path, e);
    const auto to = NeedNumber(t, "to", path, e);
    const auto count = Count(t, "count", path, e);
    std::string scale = "linear";
    if (const toml::node* s = t.get("scale")) {
      if (!s->is_string() || (s->value<std::string>() != "linear" &&
                              s->value<std::string>() != "log")) {
        e.Fail(path + "scale", "must be \"linear\" or \"log\"");
        return;
      }
      scale = *s->value<std::string>();
    }
    if (!from || !to || !count) return;
    if (scale == "log" && !(*from > 0 && *to > 0)) {
      e.Fail(path + (*from > 0 ? "to" : "from"), "a log grid needs from > 0 and to > 0");
      return;
    }
    if (*count == 1 && *from != *to) {
      e.Fail(path + "count", "a grid of 1 point needs from = to (or use values = [...])");
      return;
    }
    // Linear: (from·(n−1−j) + to·j)/(n−1); log: from·(to/from)^(j/(n−1)). Both
    // land on round values where they should (0.05..1 by 20 holds 0.5; 0.25..4
    // by 25 holds 0.5, 1, 2).
    const double n1 = static_cast<double>(*count - 1);
    for (uint64_t j = 0; j < *count; ++j) {
      const double jd = static_cast<double>(j);
      a.values.push_back(*count == 1       ? *from
                         : scale == "log" ? *from * std::pow(*to / *from, jd / n1)
                                          : (*from * (n1 - jd) + *to * jd) / n1);
    }
    // The ends exactly as written.
    a.values.front() = *from;
    a.values.back() = *to;
    a.source = Axis::Source::kGrid;
  } else {
    const auto* dist = t.get_as<std::string>("distribution");
    const std::string d = dist ? dist->get() : "";
    if (d == "uniform") {
      RejectUnknown(t, {"name", "distribution", "min", "max", "samples"}, path, e);
      const auto lo = NeedNumber(t, "min", path, e);
      const auto hi = NeedNumber(t, "max", path, e);
      if (lo && hi && !(*lo < *hi)) e.Fail(path + "max", "must be greater than min");
      if (lo && hi) a.a = *lo, a.b = *hi;
      a.source = Axis::Source::kUniform;
    } else if (d == "normal") {
      RejectUnknown(t, {"name", "distribution", "mean", "sd", "min", "max", "samples"}, path, e);
      const auto mean = NeedNumber(t, "mean", path, e);
      const auto sd = NeedNumber(t, "sd", path, e);
      if (sd && !(*sd > 0)) e.Fail(path + "sd", "must be > 0");
      if (mean && sd) a.a = *mean, a.b = *sd;
      if (t.contains("min")) {
        if (auto v = NeedNumber(t, "min", path, e)) a.lo = *v;
      }
      if (t.contains("max")) {
        if (auto v = NeedNumber(t, "max", path, e)) a.hi = *v;
      }
      if (!(a.lo < a.hi)) e.Fail(path + "max", "must be greater than min");
      if (mean && !(a.lo <= *mean && *mean <= a.hi)) {
        e.Fail(path + "mean", "must lie within [min, max]");
      }
      a.source = Axis::Source::kNormal;
    } else {
      e.Fail(path + "distribution", "must be \"uniform\" (min, max) or \"normal\" (mean, sd[, min, max])");
      return;
    }
    const auto samples = Count(t, "samples", path, e);
    if (samples) a.count = *samples;
  }
  if (!e.ok()) return;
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

void ReadBase(const toml::table& root, Spec& spec, Errors& e) {
  const toml::node* base = root.get("base");
  const toml::array* ctrl = root.get_as<toml::array>("controllers");
  if (root.contains("controllers") && !ctrl) {
    e.Fail("controllers", "must be an array of controller names (\"spsd\", \"z00\", \"pd\")");
    return;
  }
  std::vector<std::string> listed;
  if (ctrl) {
    if (ctrl->empty()) e.Fail("controllers", "empty: name at least one controller");
    for (std::size_t j = 0; j < ctrl->size(); ++j) {
      const auto s = ctrl->get(j)->value<std::string>();
      const std::string key = "controllers[" + std::to_string(j) + "]";
      if (!s || (*s != "spsd" && *s != "z00" && *s != "pd")) {
        e.Fail(key, "must be \"spsd\", \"z00\" or \"pd\"");
        return;
      }
      if (std::find(listed.begin(), listed.end(), *s) != listed.end()) {
        e.Fail(key, "\"" + *s + "\" listed twice");
      }
      listed.push_back(*s);
    }
  }
  if (!base) {
    e.Fail("base", "missing: the base scenario file (or { spsd = FILE, z00 = FILE, pd = FILE })");
    return;
  }
  if (const auto s = base->value<std::string>(); s && base->is_string()) {
    const std::string file = Resolve(spec.file, *s);
    auto loaded = config::LoadScenario(file);
    if (!loaded) {
      e.Fail("base", "cannot use \"" + file + "\": " + loaded.error.Message());
      return;
    }
    const std::string kind = control::ToString(loaded.value->controller.kind);
    if (listed.empty()) listed.push_back(kind);
    if (listed.size() != 1 || listed[0] != kind) {
      e.Fail("controllers", "base \"" + file + "\" is one scenario (controller.kind = \"" + kind +
                                "\"); to compare controllers give base = { spsd = FILE, z00 = "
                                "FILE, pd = FILE }");
      return;
    }
    spec.controllers = listed;
    spec.base_files = {file};
    return;
  }
  const toml::table* bt = base->as_table();
  if (!bt) {
    e.Fail("base", "must be a scenario file or a table { spsd = FILE, z00 = FILE, pd = FILE }");
    return;
  }
  RejectUnknown(*bt, {"spsd", "z00", "pd"}, "base.", e);
  if (listed.empty()) {
    for (const char* k : {"spsd", "z00", "pd"}) {
      if (bt->contains(k)) listed.push_back(k);
    }
  }
  if (listed.empty()) e.Fail("base", "empty: name a scenario for at least one controller");
  for (const std::string& c : listed) {
    const auto s = bt->get(c) ? bt->get(c)->value<std::string>() : std::nullopt;
    if (!s) {
      e.Fail("base." + c, "missing: controllers lists \"" + c + "\" (a scenario file)");
      return;
    }
    const std::string file = Resolve(spec.file, *s);
    auto loaded = config::LoadScenario(file);
    if (!loaded) {
      e.Fail("base." + c, "cannot use \"" + file + "\": " + loaded.error.Message());
      return;
    }
    const std::string kind = control::ToString(loaded.value->controller.kind);
    if (kind != c) {
      e.Fail("base." + c, "\"" + file + "\" has controller.kind = \"" + kind + "\"");
      return;
    }
    spec.base_files.push_back(file);
  }
  spec.controllers = listed;
}

config::Loaded<Spec> Parse(const std::string& text, const std::string& file) {
  config::Loaded<Spec> out;
  Errors e{file, std::nullopt};
  toml::parse_result parsed = toml::parse(text, file);
  if (!parsed) {
    const auto& err = parsed.error();
    out.error = {file, "",
                 std::string(err.description()) + " (line " +
                     std::to_string(err.source().begin.line) + ")"};
    return out;
  }
  const toml::table& root = parsed.table();
  Spec spec;
  spec.file = file;
  RejectUnknown(root, {"base", "controllers", "duration_s", "seed", "metrics", "axis"}, "", e);
  if (e.ok()) ReadBase(root, spec, e);
  if (e.ok() && root.contains("duration_s")) {
    const auto d = NeedNumber(root, "duration_s", "", e);
    if (d && !(*d > 0)) e.Fail("duration_s", "must be > 0 s");
    if (d) spec.duration_s = *d;
  }
  if (e.ok() && root.contains("seed")) {
    const auto s = NeedNumber(root, "seed", "", e);
    if (s && (*s != std::floor(*s) || *s < 0 || *s > 9007199254740992.0)) {
      e.Fail("seed", "must be a whole number in [0, 2^53]");
    }
    if (s && e.ok()) spec.seed = static_cast<uint64_t>(*s);
  }
  if (e.ok() && root.contains("metrics")) {
    const toml::array* m = root.get_as<toml::array>("metrics");
    const std::vector<std::string> names = MetricNames();
    if (!m || m->empty()) e.Fail("metrics", "must be a non-empty array of metric names");
    for (std::size_t j = 0; m && e.ok() && j < m->size(); ++j) {
      const auto s = m->get(j)->value<std::string>();
      if (!s || std::find(names.begin(), names.end(), *s) == names.end()) {
        e.Fail("metrics[" + std::to_string(j) + "]",
               "unknown metric (expected one of: " + Join(names) + ")");
      } else {
        spec.metrics.push_back(*s);
      }
    }
  }
  if (spec.metrics.empty()) spec.metrics = MetricNames();
  if (e.ok()) {
    const toml::node* axes = root.get("axis");
    const toml::array* arr = axes ? axes->as_array() : nullptr;
    if (axes && !arr) e.Fail("axis", "must be [[axis]] tables");
    for (std::size_t i = 0; arr && e.ok() && i < arr->size(); ++i) {
      const toml::table* t = arr->get(i)->as_table();
      if (!t) {
        e.Fail("axis[" + std::to_string(i) + "]", "must be a table");
      } else {
        ReadAxis(*t, i, spec, e);
      }
    }
  }
  if (e.ok()) {
    double points = 1;
    for (const Axis& a : spec.axes) points *= static_cast<double>(a.count);
    if (points * static_cast<double>(spec.controllers.size()) > static_cast<double>(kMaxRuns)) {
      e.Fail("axis", "the axes expand to " + Str(points * spec.controllers.size()) +
                         " runs (at most " + std::to_string(kMaxRuns) + ")");
    }
    spec.points = static_cast<uint64_t>(points);
  }
  if (!e.ok()) {
    out.error = *e.first;
    return out;
  }
  out.value = std::move(spec);
  return out;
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
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    config::Loaded<Spec> out;
    out.error = {path, "", "cannot read the file"};
    return out;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return Parse(ss.str(), path);
}

config::Loaded<Spec> LoadSpecText(const std::string& text, const std::string& file) {
  return Parse(text, file);
}

// The bases' TOML and the values the axes scale.
struct Expander::Bases {
  struct One {
    toml::table table;
    double inertia = 0, known_beta = 0, alpha = 0, viscous = 0, coulomb = 0, delta_low = 1;
    std::size_t low_segment = 0;  // first segment at the lowest Δ
  };
  std::vector<One> bases;
};

Expander::Expander(Spec spec, std::unique_ptr<Bases> bases)
    : spec_(std::move(spec)), bases_(std::move(bases)) {}
Expander::~Expander() = default;

namespace {
bool HasAxis(const Spec& s, AxisKind k) {
  return std::any_of(s.axes.begin(), s.axes.end(), [k](const Axis& a) { return a.kind == k; });
}
}  // namespace

config::Loaded<std::shared_ptr<const Expander>> Expander::Make(const Spec& spec) {
  config::Loaded<std::shared_ptr<const Expander>> out;
  auto bases = std::make_unique<Bases>();
  for (std::size_t c = 0; c < spec.base_files.size(); ++c) {
    const std::string& file = spec.base_files[c];
    toml::parse_result r = toml::parse_file(file);
    if (!r) {
      out.error = {file, "", std::string(r.error().description())};
      return out;
    }
    Bases::One b;
    b.table = std::move(r.table());
    auto loaded = config::LoadScenario(file);
    if (!loaded) {
      out.error = loaded.error;
      return out;
    }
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
      out.error = {spec.file, key, "g_scale: \"" + file + "\" has no restoring term (plant.alpha_Nm = 0)"};
      return out;
    }
    const bool delta_axis = HasAxis(spec, AxisKind::kDeltaMin) || HasAxis(spec, AxisKind::kDeltaDwell);
    if (delta_axis) {
      const toml::array* sched = b.table.at_path("fault.schedule").as_array();
      double low = 1.0;
      for (std::size_t i = 0; sched && i < sched->size(); ++i) {
        const auto* seg = sched->get(i)->as_table();
        const auto d = seg ? Number(seg->get("delta")) : std::nullopt;
        if (d && *d < low) low = *d, b.low_segment = i;
      }
      if (!sched || !(low < 1.0)) {
        out.error = {spec.file, key,
                     "delta_min / delta_dwell_s: \"" + file +
                         "\" has no [fault] schedule that drops below 1 (nothing to scale)"};
        return out;
      }
      b.delta_low = low;
      if (HasAxis(spec, AxisKind::kDeltaDwell) && b.low_segment + 1 >= sched->size()) {
        out.error = {spec.file, key,
                     "delta_dwell_s: the lowest segment of \"" + file +
                         "\"'s schedule is its last (it lasts to the end of the run)"};
        return out;
      }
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
  auto sub = [&t](const char* name) -> toml::table& {
    if (!t.get_as<toml::table>(name)) t.insert_or_assign(name, toml::table{});
    return *t.get_as<toml::table>(name);
  };
  std::string what = "sweep run " + std::to_string(index) + ", " + spec_.controllers[p.controller];
  if (spec_.duration_s) sub("run").insert_or_assign("duration_s", *spec_.duration_s);
  for (std::size_t i = 0; i < spec_.axes.size(); ++i) {
    const double x = AxisValue(spec_, i, p.point);
    p.axis_values.push_back(x);
    what += ", " + spec_.axes[i].name + " = " + AxisCell(spec_, i, p.point);
    switch (spec_.axes[i].kind) {
      case AxisKind::kDeltaMin: {
        toml::array& sched = *sub("fault").get_as<toml::array>("schedule");
        for (auto& n : sched) {
          toml::table& seg = *n.as_table();
          const double d = *Number(seg.get("delta"));
          // The lowest segment lands on x exactly; rounding never moves another below it.
          const double v = d == b.delta_low ? x : 1.0 - (1.0 - d) * (1.0 - x) / (1.0 - b.delta_low);
          seg.insert_or_assign("delta", std::min(1.0, std::max(x, v)));
        }
        sub("fault").insert_or_assign("delta_min", x);
        break;
      }
      case AxisKind::kDeltaDwell: {
        toml::table& fault = sub("fault");
        toml::array& sched = *fault.get_as<toml::array>("schedule");
        auto time = [&sched](std::size_t j) { return *Number(sched.get(j)->as_table()->get("t_s")); };
        const double shift = x - (time(b.low_segment + 1) - time(b.low_segment));
        for (std::size_t j = b.low_segment + 1; j < sched.size(); ++j) {
          sched.get(j)->as_table()->insert_or_assign("t_s", time(j) + shift);
        }
        if (const auto dwell = Number(fault.get("min_dwell_s")); dwell && *dwell > x) {
          fault.insert_or_assign("min_dwell_s", x);
        }
        break;
      }
      case AxisKind::kInertiaRatio:
        sub("plant").insert_or_assign("inertia_kg_m2", b.inertia * x);
        break;
      case AxisKind::kBetaRatio:
        sub("plant").insert_or_assign("beta_s_rad", b.known_beta * x);
        break;
      case AxisKind::kGScale:
        sub("plant").insert_or_assign("alpha_Nm", b.alpha * x);
        break;
      case AxisKind::kControlRate: {
        toml::table& run = sub("run");
        run.insert_or_assign("control_rate_hz", x);
        if (const auto log = Number(run.get("log_rate_hz")); log && *log > x) {
          run.insert_or_assign("log_rate_hz", x);
        }
        break;
      }
      case AxisKind::kCommandLatency:
        sub("run").insert_or_assign("command_latency_s", x);
        break;
      case AxisKind::kViscousRatio:
        sub("plant").insert_or_assign("viscous_Nm_s_rad", b.viscous * x);
        break;
      case AxisKind::kCoulombRatio:
        sub("plant").insert_or_assign("coulomb_Nm", b.coulomb * x);
        break;
      case AxisKind::kGShape:
        sub("plant").insert_or_assign("restoring", spec_.axes[i].labels[static_cast<std::size_t>(x)]);
        break;
      case AxisKind::kLossShare: {
        toml::table& fault = sub("fault");
        if (!fault.get_as<toml::table>("bus")) fault.insert_or_assign("bus", toml::table{});
        fault.get_as<toml::table>("bus")->insert_or_assign("loss_share", x);
        break;
      }
    }
  }
  // The point's seed drives the seeded fault stage, if the run has one.
  if (toml::table* fault = t.get_as<toml::table>("fault")) {
    if (toml::table* bus = fault->get_as<toml::table>("bus")) {
      bus->insert_or_assign("seed", static_cast<int64_t>(p.seed));
    }
  }
  std::ostringstream text;
  text << t;
  auto loaded = config::LoadScenarioText(text.str(), spec_.base_files[p.controller]);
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
