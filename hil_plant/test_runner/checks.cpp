// Check evaluation on run directories (checks.hpp).
#include "hil_plant/test_runner/checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "common/host/output_files.hpp"
#include "common/model/actuator_model.hpp"
#include "hil_plant/test_runner/scenario_edit.hpp"

namespace hil::plant::test {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::optional<std::string> ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

double Cell(const std::string& s) {
  if (s.empty()) return kNaN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() ? kNaN : v;
}

std::string Fmt(double v, const char* unit) {
  if (std::isinf(v)) return v > 0 ? "never" : "-inf";
  char b[64];
  std::snprintf(b, sizeof b, "%.4g%s%s", v, *unit ? " " : "", unit);
  return b;
}

// The rows of `s` in [t0, t1].
struct Window {
  std::size_t begin = 0, end = 0;
  [[nodiscard]] bool empty() const { return begin >= end; }
};
Window Rows(const Series& s, double t0, double t1) {
  Window w;
  const double eps = 1e-9;
  w.begin = static_cast<std::size_t>(std::lower_bound(s.t_s.begin(), s.t_s.end(), t0 - eps) -
                                     s.t_s.begin());
  w.end = static_cast<std::size_t>(std::upper_bound(s.t_s.begin(), s.t_s.end(), t1 + eps) -
                                   s.t_s.begin());
  return w;
}

double Rms(const std::vector<double>& v, Window w) {
  double sum = 0;
  for (std::size_t i = w.begin; i < w.end; ++i) sum += v[i] * v[i];
  return std::sqrt(sum / static_cast<double>(w.end - w.begin));
}

double MeanAbs(const std::vector<double>& v, Window w) {
  double sum = 0;
  for (std::size_t i = w.begin; i < w.end; ++i) sum += std::fabs(v[i]);
  return sum / static_cast<double>(w.end - w.begin);
}

double MaxAbs(const std::vector<double>& v, Window w) {
  double m = 0;
  for (std::size_t i = w.begin; i < w.end; ++i) m = std::max(m, std::fabs(v[i]));
  return m;
}

// The time from t0 until `bad` holds for no row up to the window's end
// (0: never bad; infinity: bad at its last row).
double TimeUntilGood(const Series& s, Window w, double t0,
                     const std::function<bool(std::size_t)>& bad) {
  std::size_t last_bad = w.end;
  for (std::size_t i = w.begin; i < w.end; ++i) {
    if (bad(i)) last_bad = i;
  }
  if (last_bad == w.end) return 0.0;
  if (last_bad + 1 == w.end) return kInf;
  return s.t_s[last_bad + 1] - t0;
}

std::size_t SaturatedRows(const Series& s, Window w, double limit) {
  std::size_t n = 0;
  for (std::size_t i = w.begin; i < w.end; ++i) {
    if (model::IsSaturated(s.delta[i], s.u_Nm[i], limit)) ++n;
  }
  return n;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(k, v.size() - 1)];
}

std::optional<host::Json> ReadJson(const std::string& path) {
  const std::optional<std::string> text = ReadAll(path);
  if (!text) return std::nullopt;
  host::Json j = host::Json::parse(*text, nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

// The first object below `j` that holds all of `keys` (depth first).
const host::Json* FindObject(const host::Json& j, const std::vector<std::string>& keys) {
  if (!j.is_object()) return nullptr;
  bool all = true;
  for (const std::string& k : keys) all = all && j.contains(k) && j[k].is_number();
  if (all) return &j;
  for (const auto& [k, v] : j.items()) {
    if (const host::Json* f = FindObject(v, keys)) return f;
  }
  return nullptr;
}

// A measured value, or why there is none.
struct Measured {
  std::optional<double> value;
  std::string text;  // the value with its unit
  std::string why;   // no value: the reason
};

Measured Value(double v, const char* unit) { return {v, Fmt(v, unit), ""}; }
Measured NoValue(std::string why) { return {std::nullopt, "n/a", std::move(why)}; }

// The signal-based kinds on the case's own log.
Measured MeasureSignal(const Check& c, const Series& s, const RunFiles& f, Window w) {
  switch (c.kind) {
    case CheckKind::kSettlingTime:
      return Value(
          TimeUntilGood(s, w, c.t0_s,
                        [&](std::size_t i) { return !(std::fabs(s.x_err_rad[i]) <= c.band_rad); }),
          "s");
    case CheckKind::kOvershoot: {
      const double step = s.x_d_rad[w.end - 1] - s.x_d_rad[w.begin];
      if (!(std::fabs(step) > 1e-9)) return NoValue("the reference makes no step in the window");
      const double sign = step > 0 ? 1.0 : -1.0, goal = s.x_d_rad[w.end - 1];
      double peak = 0;
      for (std::size_t i = w.begin; i < w.end; ++i) {
        peak = std::max(peak, (s.x_rad[i] - goal) * sign);
      }
      return Value(peak / std::fabs(step), "");
    }
    case CheckKind::kSteadyStateError: {
      double sum = 0;
      for (std::size_t i = w.begin; i < w.end; ++i) sum += s.x_err_rad[i];
      return Value(std::fabs(sum / static_cast<double>(w.end - w.begin)), "rad");
    }
    case CheckKind::kRmsError:
      return Value(Rms(s.x_err_rad, w), "rad");
    case CheckKind::kMaxAbsError:
      return Value(MaxAbs(s.x_err_rad, w), "rad");
    case CheckKind::kNeverSaturated:
      return Value(static_cast<double>(SaturatedRows(s, w, f.torque_limit_Nm)), "periods");
    case CheckKind::kSaturatedShare:
      return Value(static_cast<double>(SaturatedRows(s, w, f.torque_limit_Nm)) /
                       static_cast<double>(w.end - w.begin),
                   "");
    case CheckKind::kMaxAbsTauOverT:
      return Value(MaxAbs(s.tau_Nm, w) / f.torque_limit_Nm, "");
    default:
      return NoValue("not a signal check");
  }
}

Measured MeasureUGrows(const Check& c, const Series& s, Window w) {
  const Window b = Rows(s, c.baseline_t0_s, c.baseline_t1_s);
  if (b.empty()) return NoValue("no logged period in the baseline window");
  const double base = MeanAbs(s.u_Nm, b);
  if (!(base > 0)) return NoValue("mean |u| is 0 over the baseline window");
  return Value(MeanAbs(s.u_Nm, w) / base, "");
}

Measured MeasureRatio(const Check& c, const Series& s, Window w, const std::string& dir) {
  if (dir.empty()) return NoValue("the against run is missing");
  host::Result<Series> other = ReadSeries(dir + "/log.csv");
  if (!other) return NoValue(other.error.Message());
  const Window ow = Rows(*other, c.t0_s, c.t1_s);
  if (ow.empty()) return NoValue("no logged period of the against run in the window");
  const double rms_other = Rms(other->x_err_rad, ow);
  if (!(rms_other > 0)) return NoValue("the against run's RMS error is 0");
  return Value(Rms(s.x_err_rad, w) / rms_other, "");
}

// The drive delivers no torque: the plant's supervision reaction, or a
// zero command (the firmware's own safe state on a reading it refuses).
bool TorqueOff(const Series& s, std::size_t i) { return s.safe[i] || s.tau_Nm[i] == 0.0; }

Measured MeasureSafety(const Check& c, const Series& s, const RunFiles& f, Window w) {
  if (c.kind == CheckKind::kSafeStateWithin) {
    for (std::size_t i = w.begin; i < w.end; ++i) {
      if (TorqueOff(s, i))
        return Value(std::round((s.t_s[i] - c.t0_s) * f.control_rate_hz), "periods");
    }
    return Value(kInf, "periods");
  }
  return Value(TimeUntilGood(s, w, c.t0_s,
                             [&](std::size_t i) {
                               return TorqueOff(s, i) || !(std::fabs(s.x_err_rad[i]) <= c.band_rad);
                             }),
               "s");
}

Measured MeasureLatency(const Series& s, Window w) {
  std::vector<double> v;
  for (std::size_t i = w.begin; i < w.end; ++i) {
    if (std::isfinite(s.latency_s[i])) v.push_back(s.latency_s[i]);
  }
  if (v.empty()) return NoValue("log.csv has no latency_s in the window (a real-time run has)");
  return Value(Quantile(v, 0.99), "s");
}

// The kinds read from the records beside log.csv.
Measured MeasureRecords(const Check& c, const RunFiles& f) {
  if (c.kind == CheckKind::kBitIdentical) {
    const auto mine = ReadAll(f.run_dir + "/log.csv");
    const auto sim = ReadAll(f.sim_dir + "/log.csv");
    if (!mine || !sim) return NoValue("log.csv of the run or of hil-sim's run is missing");
    if (*mine == *sim) return {1.0, "identical", ""};
    const auto diff = std::mismatch(mine->begin(), mine->end(), sim->begin(), sim->end());
    const auto line = std::count(mine->begin(), diff.first, '\n') + 1;
    return {0.0, "differs at log.csv line " + std::to_string(line), ""};
  }
  const std::string file = c.kind == CheckKind::kOverrunShare ? "firmware.json" : "metrics.json";
  const std::optional<host::Json> j = ReadJson(f.run_dir + "/" + file);
  if (!j) return NoValue(file + " is missing or not JSON");
  if (c.kind == CheckKind::kBusRecordComplete) {
    if (!j->contains("bus_record")) return NoValue("metrics.json has no bus_record (no candump)");
    const bool ok = (*j)["bus_record"].value("complete", false);
    return {ok ? 1.0 : 0.0, ok ? "complete" : (*j)["bus_record"].value("problem", "incomplete"),
            ""};
  }
  if (c.kind == CheckKind::kOverrunShare) {
    const host::Json* o = FindObject(*j, {"overrun_periods", "periods"});
    if (!o || !((*o)["periods"].get<double>() > 0)) return NoValue("firmware.json has no overruns");
    return Value((*o)["overrun_periods"].get<double>() / (*o)["periods"].get<double>(), "");
  }
  const host::Json* bus = FindObject(*j, {"commands_rejected", "fault_frames_rejected"});
  if (!bus) return NoValue("metrics.json has no bus counters (a run over a bus has)");
  return Value(
      (*bus)["commands_rejected"].get<double>() + (*bus)["fault_frames_rejected"].get<double>(),
      "frames");
}

std::string BoundText(const Check& c) {
  switch (c.kind) {
    case CheckKind::kNeverSaturated:
      return "0 periods";
    case CheckKind::kBitIdentical:
      return "identical";
    case CheckKind::kBusRecordComplete:
      return "complete";
    default:
      break;
  }
  std::string b;
  if (c.min) b += ">= " + Fmt(*c.min, "");
  if (c.min && c.max) b += ", ";
  if (c.max) b += "<= " + Fmt(*c.max, "");
  return b;
}

bool Holds(const Check& c, double v) {
  if (Boundless(c.kind)) return c.kind == CheckKind::kNeverSaturated ? v == 0.0 : v == 1.0;
  if (std::isnan(v)) return false;
  return (!c.min || v >= *c.min) && (!c.max || v <= *c.max);
}

Measured Measure(const Check& c, const Series& s, const RunFiles& f, std::size_t index) {
  const Window w = Rows(s, c.t0_s, c.t1_s);
  const bool records = c.kind == CheckKind::kBitIdentical ||
                       c.kind == CheckKind::kBusRecordComplete ||
                       c.kind == CheckKind::kOverrunShare || c.kind == CheckKind::kFramesRejected;
  if (records) return MeasureRecords(c, f);
  if (w.empty()) return NoValue("no logged period in the window");
  switch (c.kind) {
    case CheckKind::kUGrows:
      return MeasureUGrows(c, s, w);
    case CheckKind::kRmsErrorRatio:
      return MeasureRatio(c, s, w, index < f.against_dirs.size() ? f.against_dirs[index] : "");
    case CheckKind::kSafeStateWithin:
    case CheckKind::kRecoveredWithin:
      return MeasureSafety(c, s, f, w);
    case CheckKind::kLatencyP99:
      return MeasureLatency(s, w);
    default:
      return MeasureSignal(c, s, f, w);
  }
}

Outcome Start(const Check& c) {
  Outcome o;
  o.name = c.name;
  o.kind = ToString(c.kind);
  o.claim = c.claim;
  o.bound_text = BoundText(c);
  return o;
}

}  // namespace

const char* ToString(Verdict v) {
  return v == Verdict::kPass ? "PASS" : v == Verdict::kFail ? "FAIL" : "ERROR";
}

host::Result<Series> ReadSeries(const std::string& path) {
  using R = host::Result<Series>;
  const std::optional<std::string> text = ReadAll(path);
  if (!text) return R::Fail(host::Error{path, "", "cannot be read"});
  std::istringstream in(*text);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = SplitAt(line, ',');
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < head.size(); ++i) col[head[i]] = i;
  const char* needed[] = {"t_s", "x_rad", "x_d_rad", "x_err_rad", "u_Nm", "tau_Nm", "delta"};
  for (const char* n : needed) {
    if (!col.count(n)) return R::Fail(host::Error{path, n, "column missing"});
  }
  Series s;
  const bool has_latency = col.count("latency_s") > 0, has_safe = col.count("plant_safe") > 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> c = SplitAt(line, ',');
    if (c.size() != head.size()) {
      return R::Fail(host::Error{path, "",
                                 "row " + std::to_string(s.size() + 2) + ": " +
                                     std::to_string(c.size()) + " cells, the header has " +
                                     std::to_string(head.size())});
    }
    s.t_s.push_back(Cell(c[col["t_s"]]));
    s.x_rad.push_back(Cell(c[col["x_rad"]]));
    s.x_d_rad.push_back(Cell(c[col["x_d_rad"]]));
    s.x_err_rad.push_back(Cell(c[col["x_err_rad"]]));
    s.u_Nm.push_back(Cell(c[col["u_Nm"]]));
    s.tau_Nm.push_back(Cell(c[col["tau_Nm"]]));
    s.delta.push_back(Cell(c[col["delta"]]));
    s.latency_s.push_back(has_latency ? Cell(c[col["latency_s"]]) : kNaN);
    s.safe.push_back(has_safe && c[col["plant_safe"]] == "1");
  }
  R out;
  out.value = std::move(s);
  return out;
}

std::vector<Outcome> Evaluate(const Case& c, const RunFiles& files) {
  host::Result<Series> series = ReadSeries(files.run_dir + "/log.csv");
  if (!series) return AllErrors(c, series.error.Message());
  std::vector<Outcome> out;
  for (std::size_t i = 0; i < c.checks.size(); ++i) {
    const Check& k = c.checks[i];
    Outcome o = Start(k);
    const Measured m = Measure(k, *series, files, i);
    o.value = m.value;
    o.value_text = m.text;
    if (!m.value) {
      o.verdict = Verdict::kError;
      o.message = m.why;
    } else {
      o.verdict = Holds(k, *m.value) ? Verdict::kPass : Verdict::kFail;
      o.message = o.verdict == Verdict::kPass ? "" : m.text + ", bound " + o.bound_text;
    }
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<Outcome> AllErrors(const Case& c, const std::string& why) {
  std::vector<Outcome> out;
  for (const Check& k : c.checks) {
    Outcome o = Start(k);
    o.value_text = "n/a";
    o.verdict = Verdict::kError;
    o.message = why;
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace hil::plant::test
