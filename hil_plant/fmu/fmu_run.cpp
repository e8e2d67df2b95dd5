#include "hil_plant/fmu/fmu_run.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hil::fmu {
namespace {

std::string Unquote(std::string s) {
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

std::vector<std::string> SplitRow(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream row(line);
  std::string cell;
  while (std::getline(row, cell, ',')) cells.push_back(Unquote(cell));
  return cells;
}

bool ToNumber(const std::string& text, double& out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return *end == '\0' && errno != ERANGE && std::isfinite(out);
}

}  // namespace

double InputTable::At(std::size_t j, double t_s, bool interpolate) const {
  const std::vector<double>& c = columns[j];
  if (t_s <= times_s.front()) return c.front();
  if (t_s >= times_s.back()) return c.back();
  const auto it = std::upper_bound(times_s.begin(), times_s.end(), t_s);
  const std::size_t i = static_cast<std::size_t>(it - times_s.begin()) - 1;
  if (!interpolate || times_s[i] == t_s) return c[i];
  const double w = (t_s - times_s[i]) / (times_s[i + 1] - times_s[i]);
  return c[i] + w * (c[i + 1] - c[i]);
}

host::Result<InputTable> ReadInputTable(const std::string& path) {
  using R = host::Result<InputTable>;
  std::ifstream in(path);
  if (!in) return R::Fail({path, "", "cannot open the input table"});
  InputTable t;
  t.file = path;
  std::string line;
  if (!std::getline(in, line)) return R::Fail({path + ":1", "", "empty: no header row"});
  const std::vector<std::string> header = SplitRow(line);
  if (header.empty() || header[0] != "time") {
    return R::Fail({path + ":1", "", "the first column must be 'time' [s]"});
  }
  t.names.assign(header.begin() + 1, header.end());
  t.columns.resize(t.names.size());
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> cells = SplitRow(line);
    const std::string where = path + ":" + std::to_string(number);
    if (cells.size() != header.size()) {
      return R::Fail({where, "", std::to_string(cells.size()) + " cells, the header has " +
                                     std::to_string(header.size())});
    }
    double v = 0;
    for (std::size_t j = 0; j < cells.size(); ++j) {
      if (!ToNumber(cells[j], v)) {
        return R::Fail({where, header[j], "'" + cells[j] + "': not a finite number"});
      }
      if (j == 0) {
        if (!t.times_s.empty() && v <= t.times_s.back()) {
          return R::Fail({where, "time", "not after the previous row's time"});
        }
        t.times_s.push_back(v);
      } else {
        t.columns[j - 1].push_back(v);
      }
    }
  }
  if (t.times_s.empty()) return R::Fail({path, "", "no data rows"});
  return R::Ok(std::move(t));
}

namespace {

struct Bound {
  const Variable* variable;
  std::size_t column;
  bool interpolate;
};

host::Result<std::vector<Bound>> BindInputs(FmuInstance& fmu, const InputTable* table) {
  using R = host::Result<std::vector<Bound>>;
  std::vector<Bound> bound;
  if (table == nullptr) return R::Ok(bound);
  for (std::size_t j = 0; j < table->names.size(); ++j) {
    auto v = fmu.Require(table->names[j], {Causality::kInput});
    if (!v) return R::Fail({table->file, table->names[j], v.error.reason});
    const Variable* var = *v.value;
    bound.push_back({var, j,
                     var->type == VarType::kReal && var->variability == Variability::kContinuous});
  }
  return R::Ok(bound);
}

host::Result<std::vector<const Variable*>> BindOutputs(FmuInstance& fmu,
                                                       const std::vector<std::string>& names) {
  using R = host::Result<std::vector<const Variable*>>;
  std::vector<const Variable*> out;
  if (names.empty()) {
    for (const Variable& v : fmu.description().variables) {
      if (v.causality == Causality::kOutput && v.type != VarType::kString) out.push_back(&v);
    }
    return R::Ok(out);
  }
  for (const std::string& n : names) {
    const Variable* v = fmu.description().Find(n);
    if (v == nullptr) return R::Fail({fmu.path(), n, "no such variable (--outputs)"});
    if (v->type == VarType::kString) return R::Fail({fmu.path(), n, "a String variable"});
    out.push_back(v);
  }
  return R::Ok(out);
}

host::Status SetInputs(FmuInstance& fmu, const std::vector<Bound>& inputs,
                       const InputTable* table, double t_s) {
  for (const Bound& b : inputs) {
    if (auto s = fmu.Set(*b.variable, table->At(b.column, t_s, b.interpolate)); !s) return s;
  }
  return {};
}

host::Status WriteRow(FmuInstance& fmu, const std::vector<const Variable*>& outputs, double t_s,
                      std::FILE* out) {
  std::fprintf(out, "%.17g", t_s);
  for (const Variable* v : outputs) {
    auto value = fmu.Get(*v);
    if (!value) return host::Status(value.error);
    std::fprintf(out, ",%.17g", *value);
  }
  std::fputc('\n', out);
  std::fflush(out);
  return {};
}

}  // namespace

host::Status RunStandalone(FmuInstance& fmu, const RunSettings& settings,
                           const InputTable* inputs, std::FILE* out) {
  const auto in = BindInputs(fmu, inputs);
  if (!in) return host::Status(in.error);
  const auto outputs = BindOutputs(fmu, settings.outputs);
  if (!outputs) return host::Status(outputs.error);
  std::fprintf(out, "time");
  for (const Variable* v : *outputs.value) std::fprintf(out, ",%s", v->name.c_str());
  std::fputc('\n', out);
  if (auto s = fmu.Initialize(settings.start_s, settings.stop_s, settings.starts); !s) return s;
  const double span = settings.stop_s - settings.start_s;
  const auto steps = static_cast<uint64_t>(std::llround(std::ceil(span / settings.step_s - 1e-9)));
  const auto time_of = [&](uint64_t k) {
    return k >= steps ? settings.stop_s
                      : settings.start_s + static_cast<double>(k) * settings.step_s;
  };
  for (uint64_t k = 0;; ++k) {
    const double t = time_of(k);
    if (auto s = SetInputs(fmu, *in.value, inputs, t); !s) return s;
    if (auto s = WriteRow(fmu, *outputs.value, t, out); !s) return s;
    if (k >= steps) break;
    if (auto s = fmu.DoStep(t, time_of(k + 1) - t); !s) return s;
  }
  return {};
}

}  // namespace hil::fmu
