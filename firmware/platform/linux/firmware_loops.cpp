#include "firmware/platform/linux/firmware_loops.hpp"

#include <cinttypes>
#include <cstdio>

#include "common/host/linux_clock.hpp"
#include "common/host/stop_signal.hpp"
#include "firmware/app/loop_timing.hpp"

namespace hil::firmware {

// The plant owns time: one step per new State. Silence is counted in
// empty waits of kWaitSliceNs: no clock read per period. A flood (any id)
// keeps the bus readable, so waits may never end empty: wake-ups that
// serve no period read the clock, and peer_timeout_s of them without a
// period is the same peer timeout.
template <typename S>
void RunLoops<S>::Lockstep(const LoopParts<S>& l, LoopReport& r) {
  const int max_silent_waits = static_cast<int>(l.o.bus.peer_timeout_s / kWaitSliceS) + 1;
  const auto peer_timeout_ns = static_cast<int64_t>(l.o.bus.peer_timeout_s * 1e9);
  int silent_waits = 0;
  int64_t stall_began_ns = -1;  // first wake-up without a period since the last one
  while (!l.task.stop_requested() && !host::StopSignalled()) {
    if (!l.bus.WaitReadable(kWaitSliceNs)) {
      if (++silent_waits > max_silent_waits) {
        r.status = ExitCode::kPeerTimeout;
        return;
      }
      continue;
    }
    silent_waits = 0;
    l.task.Poll();
    if (l.task.e2e_fault()) {
      // Two different States under one counter: not the run the plant
      // runs (a forged or stray State got through). Stop, never exit 0.
      std::fprintf(stderr,
                   "hil-firmware: E2E error: conflicting States under one counter (%" PRIu64
                   " conflicts, %u frames rejected): the run is not what the plant runs\n",
                   l.task.counters().state_conflicts, l.task.rejected_frames());
      r.status = ExitCode::kPeerTimeout;
      return;
    }
    if (l.task.ServiceLockstep()) {
      ++r.periods;
      stall_began_ns = -1;
    } else {
      const int64_t now_ns = host::MonotonicNs();
      if (stall_began_ns < 0) {
        stall_began_ns = now_ns;
      } else if (now_ns - stall_began_ns > peer_timeout_ns) {
        r.status = ExitCode::kPeerTimeout;
        return;
      }
    }
  }
}

// Both on their own clocks: clock_nanosleep to each period's planned wake,
// phase-shifted after the plant's tick; skip policy and k-overrun safe
// state from PeriodScheduler (loop_timing.hpp).
template <typename S>
void RunLoops<S>::RealTime(const LoopParts<S>& l, LoopReport& r) {
  HostTiming& timing = l.timing;
  const int64_t phase_ns = static_cast<int64_t>(l.o.phase_s * 1e9) % l.period_ns;
  l.rt_bus.Arm(host::RealtimeMinusMonotonicNs());
  app::PeriodScheduler sched(host::MonotonicNs() + phase_ns - l.period_ns, l.period_ns);
  bool overran = false;
  int64_t last_state_ns = host::MonotonicNs();
  uint64_t last_states = 0;
  while (!l.task.stop_requested() && !host::StopSignalled()) {
    const int64_t planned = sched.next_wake_ns();
    host::SleepUntilNs(planned);
    const int64_t woke = host::MonotonicNs();
    l.task.Poll();
    l.task.TickRealTime(overran);
    const int64_t done = host::MonotonicNs();
    l.rt_bus.CommitSend(done);
    const int64_t p = timing.Record(planned, woke, done);
    const uint32_t skipped = sched.Finish(done);
    overran = skipped > 0;
    r.last_done_ns = done;
    if (l.o.overrun_safe_state && sched.safe_state_due()) {
      if (sched.consecutive_overruns() == app::kSafeStateAfterOverruns) ++r.safe_state_entries;
      l.task.EnterSafeState();
    }
    if (l.trace.size() < l.trace.capacity()) {
      l.trace.push_back({r.periods, woke - planned, done - woke, p, skipped, l.task.safe()});
    }
    ++r.periods;
    // Peer watchdog on States received (the controller does not step
    // while in the safe state; the plant may still be talking).
    if (l.task.counters().states_received != last_states) {
      last_states = l.task.counters().states_received;
      last_state_ns = done;
    } else if (done - last_state_ns > static_cast<int64_t>(l.o.bus.peer_timeout_s * 1e9)) {
      r.status = ExitCode::kPeerTimeout;
      break;
    }
  }
  r.overrun_periods = sched.overrun_periods();
  r.skipped_periods = sched.total_skipped();
  r.longest_streak = sched.longest_overrun_streak();
  r.first_wake_ns = sched.first_wake_ns();
  r.next_wake_ns = sched.next_wake_ns();
}

// Event-triggered real time: block on the bus; each fresh State is served
// at once (ServeState) and its Command sent. Per period: one blocking
// recvmmsg (it also reads any backlog) and one send; a clock read (a system
// call under UML) only in one period of kClockSampleEvery, after the send,
// to time State -> Command for the statistics and the measured latency.
// The sample period of a State is (its kernel receive stamp − the start
// frame's) / T, so the reference follows the plant's clock. Deadline: the
// Command is out before the next State is due. The plant times every
// Command against its State (metrics.json: states_unanswered_in_period,
// the overrun count the gates use); here, States skipped in a backlog are
// counted exactly and late answers in the sampled periods. Overruns are
// never a reason for the safe state: that is for a blind controller, no
// fresh State for stale_limit waits of 1.5 T (ControlTask).
template <typename S>
void RunLoops<S>::EventTriggered(const LoopParts<S>& l, LoopReport& r) {
  HostTiming& timing = l.timing;
  l.rt_bus.Arm(host::RealtimeMinusMonotonicNs());
  const int64_t t0 = l.rt_bus.start_rx_ns() ? l.rt_bus.start_rx_ns() : host::MonotonicNs();
  const int64_t wait_ns = l.period_ns + l.period_ns / 2;
  // Peer timeout on the clock, read only on an empty wait (never in the steady state):
  // a count of waits would stretch with every late wake-up of a loaded host.
  const auto peer_timeout_ns = static_cast<int64_t>(l.o.bus.peer_timeout_s * 1e9);
  const bool measured = l.c.compensation == control::LatencyCompensation::kMeasured;
  // The delay after the bus this loop cannot see (--extra-latency), added to what it measures.
  const auto extra_ns = static_cast<int64_t>(l.o.extra_latency_s * 1e9);
  // State -> Command time is sampled: one clock read every kClockSampleEvery
  // periods (each read is a system call under UML; the steady state makes
  // only the wait and the send). Its running median moves in bigger steps to
  // adapt as fast per second as a per-period one would.
  app::RunningMedian compute_median(0, 4000);
  int64_t prev_rx = -1;
  uint64_t last_states = l.task.counters().states_received;
  while (!l.task.stop_requested() && !host::StopSignalled()) {
    if (!l.bus.WaitReadable(wait_ns)) {
      if (host::MonotonicNs() - (prev_rx >= 0 ? prev_rx : t0) > peer_timeout_ns) {
        r.status = ExitCode::kPeerTimeout;
        break;
      }
      ++r.stale_waits;
      l.task.TickRealTime(false);  // held command, flagged stale; safe after stale_limit
      continue;
    }
    l.task.Poll();
    const uint64_t states = l.task.counters().states_received;
    if (states == last_states) continue;  // RunControl, repeat
    // A backlog (this process was not scheduled while the plant went on):
    // the wait read it whole and the task serves the newest State; the
    // older ones were never answered before the next was due (overruns).
    const uint64_t skipped = states - last_states - 1;
    r.skipped_periods += skipped;
    r.overrun_periods += skipped;
    last_states = states;
    const int64_t rx = l.rt_bus.last_state_rx_ns();
    // The sample period: the window of its receive stamp. Not forced above the previous
    // one: a State whose send was delayed into the next window takes that window's index
    // (one period off, once) and the next State, in the same window, repeats it rather
    // than pushing every later index one period ahead.
    const int64_t k = (rx - t0) / l.period_ns;
    const int64_t sampled = t0 + k * l.period_ns;  // <= rx
    if (measured) {
      r.latency_estimate_ns = rx - sampled + compute_median.median_ns() + extra_ns;
      l.task.SetLatencyEstimate(1e-9 * static_cast<double>(r.latency_estimate_ns));
    }
    l.task.ServeState(static_cast<uint32_t>(k));
    const int64_t p = timing.RecordArrival(sampled, rx);
    int64_t served_ns = -1;  // State -> Command [ns]; -1: not sampled this period
    if (r.periods % kClockSampleEvery == 0) {
      const int64_t done = host::MonotonicNs();
      l.rt_bus.CommitSend(done);
      served_ns = done - rx;
      compute_median.Add(served_ns);
      timing.compute.Add(served_ns);
      ++r.clock_samples;
      // Sampled: answered after the next State was due (the plant counts every period).
      if (done >= rx + l.period_ns) ++r.late_in_samples;
    }
    if (l.trace.size() < l.trace.capacity()) {
      l.trace.push_back({static_cast<uint64_t>(k), rx - sampled, served_ns,
                         prev_rx >= 0 ? rx - prev_rx : p, skipped > 0 ? 1u : 0u, l.task.safe()});
    }
    prev_rx = rx;
    ++r.periods;
  }
  r.safe_state_entries = l.task.counters().safe_entries;
  r.first_wake_ns = t0;
}

template struct RunLoops<double>;
template struct RunLoops<float>;
template struct RunLoops<fixed::ControlFixed>;

}  // namespace hil::firmware
