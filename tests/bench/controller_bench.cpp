// controller_bench: step time of the SP-SD, Z00 and PD controllers (double,
// float and fixed point: fixed::ControlFixed), of one firmware control period (ControlLaw::Compute) and one plant
// period (PlantEmulator::AdvancePeriod), and hil-sim's simulated seconds per
// wall second on Example 1 (10 kHz, RunClosedLoop for 1 simulated second),
// and hil-sim with its log against its engine alone (Examples 1 and 2).
//
//   build/host/tests/bench/controller_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/config/scenario.hpp"
#include "common/fixed/fixed_scalar_math.hpp"
#include "common/control/pd_controller.hpp"
#include "common/control/spsd_controller.hpp"
#include "common/control/z00_controller.hpp"
#include "common/control/control_law.hpp"
#include "hil_plant/sim/closed_loop.hpp"
#include "hil_plant/emulator/plant_emulator.hpp"
#include "tests/support/paper_configs.hpp"

namespace {

using namespace hil;  // NOLINT: benchmark file

constexpr std::size_t kInputs = 1024;

// A cycle of realistic inputs (Example 2's reference plus a small error), so
// that nothing can be hoisted out of the loop.
template <typename S>
struct Inputs {
  std::array<control::Measurement<S>, kInputs> meas;
  std::array<control::ReferenceSample<S>, kInputs> ref;
  Inputs() {
    const auto r = testing::Example2Reference();
    for (std::size_t i = 0; i < kInputs; ++i) {
      const double t = 1e-3 * static_cast<double>(i);
      const auto s = r.At(t);
      ref[i] = {math::FromDouble<S>(s.position_rad), math::FromDouble<S>(s.velocity_rad_s),
                math::FromDouble<S>(s.acceleration_rad_s2)};
      meas[i] = {math::FromDouble<S>(s.position_rad + 0.02 * std::sin(7 * t)),
                 math::FromDouble<S>(s.velocity_rad_s + 0.1 * std::cos(5 * t))};
    }
  }
};

template <typename Controller, typename S>
void RunSteps(benchmark::State& state, Controller& c) {
  const Inputs<S> in;
  const S dt = math::FromDouble<S>(1e-3);
  std::size_t i = 0;
  for (auto _ : state) {
    auto out = c.Step(in.meas[i], in.ref[i], dt);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kInputs;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

template <typename S>
void BM_SpsdStep(benchmark::State& state) {
  control::SpsdController<S> c(testing::Example2Spsd().Cast<S>());
  RunSteps<control::SpsdController<S>, S>(state, c);
}
BENCHMARK_TEMPLATE(BM_SpsdStep, double);
BENCHMARK_TEMPLATE(BM_SpsdStep, float);
BENCHMARK_TEMPLATE(BM_SpsdStep, fixed::ControlFixed);

template <typename S>
void BM_Z00Step(benchmark::State& state) {
  control::Z00Controller<S> c(testing::Example2Z00().Cast<S>());
  RunSteps<control::Z00Controller<S>, S>(state, c);
}
BENCHMARK_TEMPLATE(BM_Z00Step, double);
BENCHMARK_TEMPLATE(BM_Z00Step, float);
BENCHMARK_TEMPLATE(BM_Z00Step, fixed::ControlFixed);

template <typename S>
void BM_PdStep(benchmark::State& state) {
  control::PdController<S> c(testing::ExactPd(testing::Example2Plant(), 15, 5).Cast<S>());
  RunSteps<control::PdController<S>, S>(state, c);
}
BENCHMARK_TEMPLATE(BM_PdStep, double);
BENCHMARK_TEMPLATE(BM_PdStep, float);
BENCHMARK_TEMPLATE(BM_PdStep, fixed::ControlFixed);

// One firmware period: reference at t_k, the selected controller's step.
template <typename S>
void BM_ControlLawCompute(benchmark::State& state) {
  const control::ControlLawConfig lc =
      testing::Example2Law(static_cast<control::ControllerKind>(state.range(0)));
  control::ControlLaw<S> law(lc);
  const Inputs<double> in;
  uint32_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k % kInputs;
    auto out = law.Compute(k, in.meas[i].position_rad, in.meas[i].velocity_rad_s);
    benchmark::DoNotOptimize(out);
    ++k;
  }
  state.SetLabel(control::ToString(lc.kind));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK_TEMPLATE(BM_ControlLawCompute, double)
    ->Arg(static_cast<int>(control::ControllerKind::kSpsd))
    ->Arg(static_cast<int>(control::ControllerKind::kZ00))
    ->Arg(static_cast<int>(control::ControllerKind::kPd));
BENCHMARK_TEMPLATE(BM_ControlLawCompute, float)
    ->Arg(static_cast<int>(control::ControllerKind::kSpsd));
BENCHMARK_TEMPLATE(BM_ControlLawCompute, fixed::ControlFixed)
    ->Arg(static_cast<int>(control::ControllerKind::kSpsd));

// One plant period: RK4 substeps over the period, u held. Arg: rate [Hz]
// (10 kHz: Example 1, one substep; 1 kHz: Example 2, four substeps of 0.25 ms).
void BM_PlantAdvancePeriod(benchmark::State& state) {
  const bool ex1 = state.range(0) == 10000;
  plant::PlantEmulatorConfig pc;
  pc.params = ex1 ? testing::Example1Plant() : testing::Example2Plant();
  pc.period_s = 1.0 / static_cast<double>(state.range(0));
  plant::PlantEmulator p(pc);
  double u = 0.5;
  for (auto _ : state) {
    // Keep it bounded: a little feedback on the state.
    u = -2.0 * p.state().position_rad - 0.5 * p.state().velocity_rad_s + 0.1;
    (void)p.ScheduleCommand(u, p.time_s());
    auto rec = p.AdvancePeriod();
    benchmark::DoNotOptimize(rec);
  }
  state.SetLabel(ex1 ? "example1 plant, 10 kHz" : "example2 plant, 1 kHz");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_PlantAdvancePeriod)->Arg(10000)->Arg(1000);

// hil-sim's engine on Example 1 (10 kHz: 10^4 periods per simulated second,
// through the bus quantization, metrics every period, no log). Counter
// sim_s_per_wall_s: simulated seconds per wall-clock second.
template <typename S>
void BM_HilSimExample1(benchmark::State& state) {
  const std::string path = std::string(HIL_SOURCE_DIR) + "/scenarios/paper/example1.toml";
  const auto loaded = config::LoadScenario(path);
  if (!loaded) {
    state.SkipWithError(loaded.error.Message().c_str());
    return;
  }
  plant::SimOptions opt = plant::OptionsFrom(loaded.value->controller.run);
  opt.duration_s = 1.0;
  double wall_s = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    plant::RunMetrics metrics;
    if (!plant::RunClosedLoop<S>(*loaded.value, opt, metrics, nullptr)) state.SkipWithError("loop failed");
    auto m = metrics.Summary();
    benchmark::DoNotOptimize(m);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double simulated_s = static_cast<double>(state.iterations()) * opt.duration_s;
  state.counters["sim_s_per_wall_s"] = simulated_s / wall_s;
  state.counters["periods_per_wall_s"] = simulated_s * opt.control_rate_hz / wall_s;
}
BENCHMARK_TEMPLATE(BM_HilSimExample1, double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_HilSimExample1, float)->Unit(benchmark::kMillisecond)->UseRealTime();

// hil-sim with its log against its engine alone, in the same run: each
// iteration runs the closed loop twice, once keeping only metrics and once
// also writing log.csv as hil-sim does (plant::LogStream, waiting when
// full: to_chars rows formatted by a writer thread, buffered writes, fsync
// and the final rename), alternating so both see the same
// machine. Counters: engine_s and with_log_s per iteration, finish_s (of
// with_log_s, LogStream::Finish: the rows still queued, the fsync, the
// rename), and log_over_engine (the goal: at most 1.1).
void BM_HilSimLogOverhead(benchmark::State& state) {
  const bool ex1 = state.range(0) == 1;
  const std::string path = std::string(HIL_SOURCE_DIR) + "/scenarios/paper/" +
                           (ex1 ? "example1.toml" : "example2_spsd.toml");
  const auto loaded = config::LoadScenario(path);
  if (!loaded) {
    state.SkipWithError(loaded.error.Message().c_str());
    return;
  }
  plant::SimOptions opt = plant::OptionsFrom(loaded.value->controller.run);
  // The scenario's whole run (Example 1: 10^6 periods, 10^5 rows; Example 2:
  // 6·10^4 periods and rows), so the file's open, fsync and rename weigh as in hil-sim.
  const char* tmp = std::getenv("TMPDIR");
  const std::string log_path = std::string(tmp ? tmp : "/tmp") + "/controller_bench_log.csv";
  double engine_s = 0.0, with_log_s = 0.0, finish_s = 0.0;
  uint64_t rows = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    plant::RunMetrics m1;
    if (!plant::RunClosedLoop<double>(*loaded.value, opt, m1, nullptr)) {
      state.SkipWithError("loop failed");
    }
    // A fresh run directory, as hil-sim's (it clears the previous run's
    // files first): renaming over an existing log.csv would add the file
    // system's replace-by-rename writeback, which a new --out never pays.
    std::remove(log_path.c_str());
    auto t1 = std::chrono::steady_clock::now();
    plant::RunMetrics m2;
    plant::LogStream log(std::size_t{1} << 15, false, plant::LogStream::WhenFull::kWait);
    host::Status s = log.Start(log_path);
    const bool ran = s && plant::RunClosedLoop<double>(*loaded.value, opt, m2, &log);
    const auto t_finish = std::chrono::steady_clock::now();
    const host::Status finished = log.Finish();
    if (s) s = finished;
    if (!s || !ran) state.SkipWithError(("log run failed: " + s.Message()).c_str());
    auto t2 = std::chrono::steady_clock::now();
    engine_s += std::chrono::duration<double>(t1 - t0).count();
    with_log_s += std::chrono::duration<double>(t2 - t1).count();
    finish_s += std::chrono::duration<double>(t2 - t_finish).count();
    rows = log.counts().rows;
  }
  std::remove(log_path.c_str());
  const auto n = static_cast<double>(state.iterations());
  state.counters["engine_s"] = engine_s / n;
  state.counters["with_log_s"] = with_log_s / n;
  state.counters["finish_s"] = finish_s / n;  // the tail: last rows, fsync, rename
  state.counters["log_over_engine"] = with_log_s / engine_s;
  state.counters["log_rows"] = static_cast<double>(rows);
  state.SetLabel(ex1 ? "example1: 10 kHz, 1 row in 10 periods" : "example2: 1 kHz, 1 row a period");
}
BENCHMARK(BM_HilSimLogOverhead)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
