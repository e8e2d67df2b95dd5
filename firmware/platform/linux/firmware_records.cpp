#include "firmware/platform/linux/firmware_records.hpp"

#include <cinttypes>
#include <cstdio>

#include "common/protocol/e2e.hpp"

namespace hil::firmware {

const std::vector<std::string>& FirmwareFiles() {
  static const std::vector<std::string> files = {"firmware.csv", "firmware.json", "timing.csv"};
  return files;
}

host::Json HistogramJson(const HostTiming::Histogram& h) {
  return host::Json{{"count", h.count()},
                    {"p50_us", h.Quantile(0.5) / 1e3},
                    {"p99_us", h.Quantile(0.99) / 1e3},
                    {"p999_us", h.Quantile(0.999) / 1e3},
                    {"max_us", h.max() / 1e3},
                    {"mean_us", h.mean() / 1e3}};
}

namespace {

// Every E2E result by name, with the frames the counter steps say were lost
// when `with_lost`.
host::Json E2eJson(const protocol::E2eCounters& c, bool with_lost) {
  host::Json j;
  for (std::size_t i = 0; i < protocol::kE2eResultCount; ++i) {
    j[protocol::ToString(static_cast<protocol::E2eResult>(i))] = c.by_result[i];
  }
  if (with_lost) j["lost_frames"] = c.lost_frames;
  return j;
}

const char* RunStatusName(ExitCode status) {
  if (status == ExitCode::kOk) return "completed";
  return status == ExitCode::kInterrupted ? "interrupted" : "peer_timeout";
}

// The task's counters and the run's setup (both modes).
host::Json CountersJson(const FirmwareFacts& f, const LoopReport& r) {
  const app::TaskCounters& k = f.counters;
  return host::Json{{"mode", f.options.bus.lockstep ? "lockstep" : "realtime"},
                    {"scalar", host::ToString(f.options.scalar)},
                    {"control_rate_hz", f.rate_hz},
                    {"steps", k.steps},
                    {"commands_sent", k.commands_sent},
                    {"send_failures", k.send_failures},
                    {"states_repeated", k.states_repeated},
                    {"stale_periods", k.stale_periods},
                    {"safe_periods", k.safe_periods},
                    {"safe_entries", k.safe_entries},
                    {"safe_exits", k.safe_exits},
                    {"rejected_frames", f.rejected_frames},
                    {"rejected_by_controller", k.rejected_by_controller},
                    {"readings_unavailable", k.readings_unavailable},
                    {"frames_ignored", k.frames_ignored},
                    {"state_e2e", E2eJson(k.state_e2e, false)},
                    {"run_control_e2e", E2eJson(k.control_e2e, true)},
                    {"state_conflicts", k.state_conflicts},
                    {"run_control_unbound", k.stops_unbound},
                    {"run_control_refused_before_start", k.starts_refused},
                    {"run_nonce", f.run_nonce},
                    {"e2e_fault", f.e2e_fault},
                    {"heap_allocations_in_loop", r.allocations},
                    {"page_faults_in_loop", r.page_faults},
                    {"loop_periods", r.periods},
                    {"run_status", RunStatusName(r.status)},
                    {"log_rows", f.log_rows},
                    {"log_rows_dropped", f.log_rows_dropped},
                    {"record_complete", f.log_rows_dropped == 0},
                    {"max_safe_share", f.options.max_safe_share},
                    {"rt_memory_locked", f.rt.memory_locked},
                    {"rt_sched_fifo", f.rt.fifo},
                    {"bus_system_calls_in_loop", r.system_calls},
                    {"latency_compensation", control::ToString(f.controller.compensation)},
                    {"latency_compensation_s", f.controller.compensation_latency_s},
                    {"latency_compensation_extra_s", f.options.extra_latency_s}};
}

// Event-triggered real time: State -> Command and the sample grid.
host::Json EventTimingJson(const FirmwareFacts& f, const LoopReport& r) {
  const HostTiming& t = f.timing;
  return host::Json{
      {"state_to_command", HistogramJson(t.compute)},
      {"sample_age_at_receipt", HistogramJson(t.wake_latency)},
      {"state_interval", HistogramJson(t.period)},
      {"round_trip", HistogramJson(t.round_trip)},
      {"period_target_ns", f.period_ns},
      // The start frame's receive time: sample window k is [origin + kT, origin + (k+1)T).
      {"sample_grid_origin_ns", r.first_wake_ns},
      {"periods", r.periods},
      {"overrun_periods", r.overrun_periods},
      // States read in one backlog behind a newer one: never served (overruns too).
      {"skipped_states", r.skipped_periods},
      // State -> Command timed in one period of kClockSampleEvery (no clock read in
      // the others); the plant's metrics.json times every Command.
      {"clock_sampled_periods", r.clock_samples},
      {"late_in_clock_samples", r.late_in_samples},
      {"stale_waits", r.stale_waits},
      {"safe_state_entries", r.safe_state_entries},
      {"latency_estimate_us", 1e-3 * static_cast<double>(r.latency_estimate_ns)},
      {"system_calls_per_period",
       r.periods ? static_cast<double>(r.system_calls) / static_cast<double>(r.periods) : 0.0}};
}

// Timer-triggered real time: wake-ups on the firmware's own period grid.
host::Json TimerTimingJson(const FirmwareFacts& f, const LoopReport& r) {
  const HostTiming& t = f.timing;
  return host::Json{{"wake_latency", HistogramJson(t.wake_latency)},
                    {"compute", HistogramJson(t.compute)},
                    {"period", HistogramJson(t.period)},
                    {"period_jitter", HistogramJson(t.jitter)},
                    {"round_trip", HistogramJson(t.round_trip)},
                    {"period_target_us", static_cast<double>(f.period_ns) / 1e3},
                    {"period_target_ns", f.period_ns},
                    {"periods", r.periods},
                    {"overrun_periods", r.overrun_periods},
                    {"skipped_periods", r.skipped_periods},
                    {"longest_overrun_streak", r.longest_streak},
                    {"safe_state_after_overruns", app::kSafeStateAfterOverruns},
                    {"safe_state_entries", r.safe_state_entries},
                    // Grid accounting: next_planned = first_planned + (periods + skipped)·T
                    // and next_planned − T ≤ last_done < next_planned (no drift).
                    {"first_planned_wake_ns", r.first_wake_ns},
                    {"next_planned_wake_ns", r.next_wake_ns},
                    {"last_done_ns", r.last_done_ns}};
}

}  // namespace

host::Json FirmwareJson(const FirmwareFacts& f, const LoopReport& r) {
  host::Json j = CountersJson(f, r);
  host::AddBusStats(j, f.bus, "bus_");
  if (f.options.bus.lockstep) return j;
  const bool event = f.options.trigger == Trigger::kState;
  j["trigger"] = event ? "state" : "timer";
  j["timing"] = event ? EventTimingJson(f, r) : TimerTimingJson(f, r);
  return j;
}

host::Status WriteTimingCsv(const std::string& path, Trigger trigger,
                            const std::vector<PeriodTrace>& trace) {
  // Event-triggered: the sample's period, its age when received, State →
  // Command (-1: not timed in this period), the interval since the
  // previous State, overrun (1: older States were skipped for this one).
  std::string csv = trigger == Trigger::kState
                        ? "period,sample_age_ns,state_to_command_ns,state_interval_ns,overrun,safe"
                        : "period,wake_latency_ns,compute_ns,period_ns,overrun,safe";
  char line[256];
  for (const PeriodTrace& t : trace) {
    std::snprintf(line, sizeof line, "\n%" PRIu64 ",%" PRId64 ",%" PRId64 ",%" PRId64 ",%u,%d",
                  t.period, t.wake_latency_ns, t.compute_ns, t.period_ns, t.skipped,
                  t.safe ? 1 : 0);
    csv += line;
  }
  return host::WriteTextFile(path, csv);
}

}  // namespace hil::firmware
