// The sweep's table, its pool, shards and merge (sweep_table.hpp).
#include "hil_plant/sweep/sweep_table.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "common/design/design_check.hpp"
#include "hil_plant/fmu/fmu_plant.hpp"
#include "hil_plant/run/design_report.hpp"
#include "hil_plant/run/run_plan.hpp"
#include "hil_plant/sim/scalar_dispatch.hpp"

namespace hil::plant::sweep {
namespace {

// One metric column: its name and its figure in a summary.
struct MetricColumn {
  const char* name;
  double (*get)(const MetricsSummary&, bool* present);
};

template <Figure MetricsSummary::*F>
double FigureOf(const MetricsSummary& m, bool* present) {
  *present = (m.*F).has_value();
  return *present ? *(m.*F) : 0.0;
}
template <uint64_t MetricsSummary::*F>
double CountOf(const MetricsSummary& m, bool* present) {
  *present = true;
  return static_cast<double>(m.*F);
}

constexpr MetricColumn kMetrics[] = {
    {"periods", &CountOf<&MetricsSummary::periods>},
    {"periods_after_5s", &CountOf<&MetricsSummary::periods_after_5s>},
    {"periods_healthy", &CountOf<&MetricsSummary::periods_healthy>},
    {"periods_faulty", &CountOf<&MetricsSummary::periods_faulty>},
    {"rms_error_rad", &FigureOf<&MetricsSummary::rms_error_rad>},
    {"peak_abs_u_Nm", &FigureOf<&MetricsSummary::peak_abs_u_Nm>},
    {"peak_abs_tau_Nm", &FigureOf<&MetricsSummary::peak_abs_tau_Nm>},
    {"saturated_fraction", &FigureOf<&MetricsSummary::saturated_fraction>},
    {"final_abs_error_rad", &FigureOf<&MetricsSummary::final_abs_error_rad>},
    {"rms_error_after_5s_rad", &FigureOf<&MetricsSummary::rms_error_after_5s_rad>},
    {"max_abs_error_after_5s_rad", &FigureOf<&MetricsSummary::max_abs_error_after_5s_rad>},
    {"mean_abs_u_healthy_Nm", &FigureOf<&MetricsSummary::mean_abs_u_healthy_Nm>},
    {"mean_abs_u_faulty_Nm", &FigureOf<&MetricsSummary::mean_abs_u_faulty_Nm>},
};

// Columns every table has after the axes (docs/sweep.md lists them).
constexpr const char* kFixedColumns =
    "completed,torque_limit_Nm,design_guaranteed,design_epsilon_ok,design_input_bound_Nm,"
    "design_input_bound_ok,design_sampling_ok,design_max_latency_s";

void Append(std::string& s, double v) {
  char b[32];
  std::snprintf(b, sizeof b, ",%.10g", v);
  s += b;
}

bool ReadFile(const std::string& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return true;
}

}  // namespace

std::vector<std::string> MetricNames() {
  std::vector<std::string> v;
  for (const auto& m : kMetrics) v.emplace_back(m.name);
  return v;
}

std::string Header(const Spec& spec) {
  std::string h = "run,point,seed,controller";
  for (const Axis& a : spec.axes) h += "," + a.name;
  h += ",";
  h += kFixedColumns;
  for (const std::string& m : spec.metrics) h += "," + m;
  return h;
}

std::string RowKey(const Spec& spec, uint64_t run) {
  const uint64_t point = run / spec.controllers.size();
  std::string s = std::to_string(run) + "," + std::to_string(point) + "," +
                  std::to_string(PointSeed(spec.seed, point)) + "," +
                  spec.controllers[run % spec.controllers.size()];
  for (std::size_t i = 0; i < spec.axes.size(); ++i) s += "," + AxisCell(spec, i, point);
  return s;
}

std::string RunRow(const Spec& spec, const RunPlan& plan, bool* completed_out) {
  const config::Scenario& s = plan.scenario;
  SimOptions opt = OptionsFrom(s.controller.run);
  RunMetrics metrics;
  // [plant.fmu]: a fresh instance per run (checked when the spec was read).
  auto fmu = fmu::OpenScenarioPlant(s, opt.duration_s);
  if (fmu) opt.dynamics = fmu.value->get();
  const bool completed =
      fmu && RunWithScalar(host::ScalarKind::kDouble, s, opt, metrics, nullptr, {});
  if (completed_out) *completed_out = completed;
  const MetricsSummary m = metrics.Summary();
  const control::DesignReport d =
      control::CheckDesign(DesignInputsFor(s, opt.control_rate_hz, opt.command_latency_s));
  const bool sampling_ok = d.compensation_latency_s > 0 ? d.compensation_enough : d.sampling_ok;
  std::string row = RowKey(spec, plan.index);
  row += completed ? ",1" : ",0";
  Append(row, s.plant.params.torque_limit_Nm);
  row += d.guaranteed ? ",1" : ",0";
  row += d.epsilon_ok ? ",1" : ",0";
  Append(row, d.input_bound_Nm);
  row += d.input_bound_ok ? ",1" : ",0";
  row += sampling_ok ? ",1" : ",0";
  Append(row, d.max_latency_s);
  for (const std::string& name : spec.metrics) {
    for (const auto& c : kMetrics) {
      if (name != c.name) continue;
      bool present = false;
      const double v = c.get(m, &present);
      if (present) {
        Append(row, v);
      } else {
        row += ",";  // absent figure (e.g. no period after 5 s): an empty cell
      }
    }
  }
  return row;
}

PoolResult RunPool(const Expander& ex, uint64_t first, uint64_t last, int workers,
                   const std::function<void(uint64_t)>& done) {
  PoolResult r;
  r.rows.assign(static_cast<std::size_t>(last - first), std::string());
  std::atomic<uint64_t> next{first};
  std::atomic<uint64_t> failed{0};
  std::mutex m;  // guards r.error and `done`
  uint64_t finished = 0;
  auto work = [&] {
    for (;;) {
      const uint64_t i = next.fetch_add(1);
      if (i >= last) return;
      auto plan = ex.Plan(i);
      if (!plan) {
        std::lock_guard<std::mutex> lock(m);
        if (r.error.empty()) r.error = plan.error.Message();
        next.store(last);  // stop the others
        return;
      }
      bool completed = false;
      std::string row = RunRow(ex.spec(), *plan.value, &completed);
      if (!completed) failed.fetch_add(1);
      r.rows[static_cast<std::size_t>(i - first)] = std::move(row);
      if (done) {
        std::lock_guard<std::mutex> lock(m);
        done(++finished);
      }
    }
  };
  const int n = workers < 1 ? 1 : workers;
  std::vector<std::thread> pool;
  for (int w = 1; w < n; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  r.failed_runs = failed.load();
  return r;
}

Range ChunkRange(uint64_t runs, uint64_t chunk, uint64_t chunks) {
  // Balanced: chunk c holds [c·N/K, (c+1)·N/K).
  return {chunk * runs / chunks, (chunk + 1) * runs / chunks};
}

std::string ShardPath(const std::string& dir, uint64_t chunk) {
  return dir + "/shard-" + std::to_string(chunk) + ".csv";
}

bool WriteAtomically(const std::string& path, const std::string& text, std::string* err) {
  const std::string part = path + ".part";
  std::FILE* f = std::fopen(part.c_str(), "wb");
  if (!f) {
    *err = part + ": " + std::strerror(errno);
    return false;
  }
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() &&
                  std::fflush(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    *err = part + ": write failed";
    return false;
  }
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    *err = path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

MergeResult MergeShards(const Expander& ex, const std::string& dir, uint64_t chunks) {
  MergeResult r;
  const Spec& spec = ex.spec();
  const std::string header = Header(spec);
  r.table = header + "\n";
  for (uint64_t c = 0; c < chunks; ++c) {
    const Range range = ChunkRange(spec.runs(), c, chunks);
    std::string text;
    auto bad = [&](const std::string& why) {
      r.bad.push_back(c);
      r.why.push_back(ShardPath(dir, c) + ": " + why);
    };
    if (!ReadFile(ShardPath(dir, c), &text)) {
      bad("missing (the array task did not finish)");
      continue;
    }
    std::istringstream lines(text);
    std::string line;
    if (!std::getline(lines, line) || line != header) {
      bad("its header is not this spec's table");
      continue;
    }
    std::string rows;
    uint64_t run = range.first;
    bool ok = true;
    while (std::getline(lines, line)) {
      const std::string key = RowKey(spec, run);
      if (run >= range.last || line.compare(0, key.size(), key) != 0 ||
          line.size() <= key.size() || line[key.size()] != ',') {
        bad("row " + std::to_string(run - range.first + 1) + " is not run " + std::to_string(run) +
            " of this spec");
        ok = false;
        break;
      }
      rows += line + "\n";
      ++run;
    }
    if (!ok) continue;
    if (run != range.last) {
      bad("incomplete: " + std::to_string(run - range.first) + " of " +
          std::to_string(range.last - range.first) + " runs");
      continue;
    }
    r.table += rows;
  }
  return r;
}

}  // namespace hil::plant::sweep
