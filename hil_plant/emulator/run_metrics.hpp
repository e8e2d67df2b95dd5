// Figures of a closed-loop run, accumulated over every control period (not
// only the logged ones). Constant memory; Add() never allocates.
#pragma once

#include <cmath>
#include <cstdint>

#include "hil_plant/emulator/plant_emulator.hpp"

namespace hil::plant {

// A figure over a window of periods: absent when the window holds none.
// (std::optional's shape, with what the metrics need; <optional> stays off
// the MCU build, which reaches this file through the SIL image.)
class Figure {
 public:
  constexpr Figure() = default;
  constexpr Figure(double value) : present_(true), value_(value) {}  // NOLINT: implicit
  [[nodiscard]] constexpr bool has_value() const { return present_; }
  constexpr explicit operator bool() const { return present_; }
  // The value; only meaningful when has_value().
  constexpr double operator*() const { return value_; }
  [[nodiscard]] constexpr double value_or(double absent) const {
    return present_ ? value_ : absent;
  }
  friend constexpr bool operator==(const Figure& a, const Figure& b) {
    return a.present_ == b.present_ && (!a.present_ || a.value_ == b.value_);
  }
  friend constexpr bool operator!=(const Figure& a, const Figure& b) { return !(a == b); }

 private:
  bool present_ = false;
  double value_ = 0.0;
};

// A figure over a window that holds no period (a run shorter than the
// settling time, a run without a fault) does not exist: it is absent (a default Figure),
// never 0 (which would read as perfect tracking). The period counts say how
// many periods each window holds.
// Periods whose State the [fault.sensor] stage changed, per kind (a period
// with two kinds counts in both).
struct SensorFaultPeriods {
  uint64_t stuck = 0;
  uint64_t spike = 0;
  uint64_t nan = 0;
  uint64_t bias = 0;  // bias or drift
  uint64_t noise = 0;
  uint64_t dropout = 0;

  void Add(uint8_t bits) {
    stuck += (bits & model::kSensorStuck) ? 1 : 0;
    spike += (bits & model::kSensorSpike) ? 1 : 0;
    nan += (bits & model::kSensorNan) ? 1 : 0;
    bias += (bits & model::kSensorBias) ? 1 : 0;
    noise += (bits & model::kSensorNoise) ? 1 : 0;
    dropout += (bits & model::kSensorDropout) ? 1 : 0;
  }
};

struct MetricsSummary {
  uint64_t periods = 0;
  uint64_t periods_after_5s = 0;    // periods with t ≥ kSettleTimeS
  uint64_t periods_healthy = 0;     // of those, with Δ = 1
  uint64_t periods_faulty = 0;      // of those, with Δ < 1
  // Whole-run figures (absent only for a run of 0 periods).
  Figure rms_error_rad;
  Figure peak_abs_u_Nm;
  Figure peak_abs_tau_Nm;
  Figure saturated_fraction;   // share of periods with |Δ u| ≥ T
  Figure final_abs_error_rad;
  // After the settling time (absent if the run ends before it).
  Figure rms_error_after_5s_rad;
  Figure max_abs_error_after_5s_rad;
  // Mean |u| after the settling time, while Δ = 1 and while Δ < 1 (absent
  // if never): the paper's Fig. 2 remark, u grows during the fault.
  Figure mean_abs_u_healthy_Nm;
  Figure mean_abs_u_faulty_Nm;
  SensorFaultPeriods sensor_fault_periods;
};

class RunMetrics {
 public:
  static constexpr double kSettleTimeS = 5.0;

  void Add(double t_s, double error_rad, double u_Nm, double tau_Nm, double delta,
           bool saturated) {
    ++n_;
    sum_sq_ += error_rad * error_rad;
    if (t_s >= kSettleTimeS) {
      ++n_after_;
      sum_sq_after_ += error_rad * error_rad;
      max_after_ = PeakOf(max_after_, std::fabs(error_rad));
    }
    peak_u_ = PeakOf(peak_u_, std::fabs(u_Nm));
    peak_tau_ = PeakOf(peak_tau_, std::fabs(tau_Nm));
    if (saturated) ++n_saturated_;
    if (t_s < kSettleTimeS) {
      // the start-up transient says nothing about the fault
    } else if (delta < 1.0) {
      ++n_faulty_;
      sum_abs_u_faulty_ += std::fabs(u_Nm);
    } else {
      ++n_healthy_;
      sum_abs_u_healthy_ += std::fabs(u_Nm);
    }
    last_error_ = error_rad;
  }

  // The [fault.sensor] kinds of one period's State (PeriodRecord::sensor_faults).
  void AddSensorFaults(uint8_t bits) {
    if (bits != 0) sensor_.Add(bits);
  }

  [[nodiscard]] MetricsSummary Summary() const {
    MetricsSummary s;
    s.sensor_fault_periods = sensor_;
    s.periods = n_;
    s.periods_after_5s = n_after_;
    s.periods_healthy = n_healthy_;
    s.periods_faulty = n_faulty_;
    if (n_ == 0) return s;
    s.rms_error_rad = std::sqrt(sum_sq_ / static_cast<double>(n_));
    s.peak_abs_u_Nm = peak_u_;
    s.peak_abs_tau_Nm = peak_tau_;
    s.saturated_fraction = static_cast<double>(n_saturated_) / static_cast<double>(n_);
    s.final_abs_error_rad = std::fabs(last_error_);
    if (n_after_ > 0) {
      s.rms_error_after_5s_rad = std::sqrt(sum_sq_after_ / static_cast<double>(n_after_));
      s.max_abs_error_after_5s_rad = max_after_;
    }
    if (n_healthy_ > 0) s.mean_abs_u_healthy_Nm = sum_abs_u_healthy_ / static_cast<double>(n_healthy_);
    if (n_faulty_ > 0) s.mean_abs_u_faulty_Nm = sum_abs_u_faulty_ / static_cast<double>(n_faulty_);
    return s;
  }

 private:
  uint64_t n_ = 0, n_after_ = 0, n_saturated_ = 0, n_faulty_ = 0, n_healthy_ = 0;
  // std::fmax(peak, magnitude) for a peak that is never NaN (it starts at 0):
  // a NaN magnitude leaves it as it is. Inline, without the library call.
  static double PeakOf(double peak, double magnitude) {
    return magnitude > peak ? magnitude : peak;
  }

  double sum_sq_ = 0.0, sum_sq_after_ = 0.0, max_after_ = 0.0;
  double peak_u_ = 0.0, peak_tau_ = 0.0, last_error_ = 0.0;
  double sum_abs_u_faulty_ = 0.0, sum_abs_u_healthy_ = 0.0;
  SensorFaultPeriods sensor_;
};

/// Adds period `rec` as every driver records it: the sampled error against
/// the reference position x_d(t_k) [rad], the command computed for period k
/// [N·m], and the actuator's τ, Δ and saturation over the period.
inline void AddPeriod(RunMetrics& metrics, const PeriodRecord& rec, double x_d_rad, double u_Nm) {
  metrics.Add(rec.t_s, rec.start.position_rad - x_d_rad, u_Nm, rec.tau_Nm, rec.delta,
              rec.saturated);
  metrics.AddSensorFaults(rec.sensor_faults);
}

}  // namespace hil::plant
