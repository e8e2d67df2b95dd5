// The Lyapunov function of eqs. (10)–(12), read as docs/paper_notes.md says
// (cross term ε·m·σ1·ẋ̄, γ = Δ = 1), along a simulated trajectory of a
// configuration that satisfies (7): Example 2's plant and gains, Δ = 1,
// ε = 0.9 × bound (7) with δ_m = 1, 20 s. The loop is driven here directly
// (PlantEmulator + SpsdController, no bus quantization) at 10 kHz and 20 kHz
// so that the sampled-data loop approximates the continuous one, with
// per-period access to φ̂.
//
//   V2 = ½ m ẋ̄² + ε m σ1(K1 x̄) ẋ̄ + ∫₀^x̄ σ1(K1 r) dr
//        + Σᵢ (1/k_ai) ∫₀^φ̄ᵢ [σ_ai(r + φ*ᵢ) − σ_ai(φ*ᵢ)] dr,   σ_ai(φ*ᵢ) = θ*ᵢ
//
// with ∫₀^x̄ σ1(K1 r) dr = I_σ1(K1 x̄)/K1 and the φ integral
// I_σai(φ̂ᵢ) − I_σai(φ*ᵢ) − θ*ᵢ (φ̂ᵢ − φ*ᵢ), I = SaturationIntegral.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/design/design_check.hpp"
#include "common/control/spsd_controller.hpp"
#include "hil_plant/emulator/plant_emulator.hpp"
#include "tests/support/paper_configs.hpp"

namespace hil::testing {
namespace {

struct LyapunovRun {
  std::vector<double> t, v2, v2_printed;  // V2 as read, and with (11) as printed
  std::vector<double> abs_xbar, abs_vbar;
  double final_abs_xbar = 0, final_abs_vbar = 0;  // max over the last second
  double epsilon = 0;
};

control::SpsdConfig<double> GuaranteedConfig(double* epsilon_bound) {
  control::SpsdConfig<double> c = Example2Spsd();
  control::DesignInputs in;
  in.plant = Example2Plant();
  in.controller = c;
  in.reference = Example2Reference();
  in.delta_min = 1.0;
  const control::DesignReport r = control::CheckDesign(in);
  *epsilon_bound = r.epsilon_max;
  c.epsilon = 0.9 * r.epsilon_max;
  return c;
}

LyapunovRun Simulate(double rate_hz, double duration_s) {
  LyapunovRun out;
  double bound = 0;
  const control::SpsdConfig<double> c = GuaranteedConfig(&bound);
  out.epsilon = c.epsilon;
  const model::PlantParams p = Example2Plant();
  const auto ref = Example2Reference();
  const double m = p.inertia_kg_m2;
  // θ* = [m, f_v, f_c, α] (Δ = 1) and φ*ᵢ = σ_ai⁻¹(θ*ᵢ) = atanh(θ*ᵢ / M_ai).
  const double theta[4] = {m, p.viscous_Nm_s_rad, p.coulomb_Nm, p.alpha_Nm};
  double phi_star[4];
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(theta[i], c.sigma_a[i].bound) << "σ_a bound must cover θ*";
    phi_star[i] = std::atanh(theta[i] / c.sigma_a[i].bound);
  }

  plant::PlantEmulatorConfig pc;
  pc.params = p;
  pc.period_s = 1.0 / rate_hz;
  pc.max_substep_s = 1e-4;
  plant::PlantEmulator plant(pc);
  control::SpsdController<double> ctl(c);
  const auto n = static_cast<long>(std::llround(duration_s * rate_hz));
  for (long k = 0; k <= n; ++k) {
    const double t = plant.time_s();
    const model::PlantState s = plant.state();
    const auto r = ref.At(t);
    const double xbar = s.position_rad - r.position_rad;
    const double vbar = s.velocity_rad_s - r.velocity_rad_s;
    const double s1 = c.sigma1(c.k1 * xbar);
    const double potential = control::SaturationIntegral(c.sigma1, c.k1 * xbar) / c.k1;
    double adapt = 0;
    for (int i = 0; i < 4; ++i) {
      const double ph = ctl.state().phi_hat(i);
      adapt +=
          (control::SaturationIntegral(c.sigma_a[i], ph) -
           control::SaturationIntegral(c.sigma_a[i], phi_star[i]) - theta[i] * (ph - phi_star[i])) /
          c.k_a(i);
    }
    const double kinetic = 0.5 * m * vbar * vbar;
    out.t.push_back(t);
    out.v2.push_back(kinetic + c.epsilon * m * s1 * vbar + potential + adapt);
    out.v2_printed.push_back(kinetic + c.epsilon * s1 * vbar + potential + adapt);
    out.abs_xbar.push_back(std::fabs(xbar));
    out.abs_vbar.push_back(std::fabs(vbar));
    if (t >= duration_s - 1.0) {
      out.final_abs_xbar = std::fmax(out.final_abs_xbar, std::fabs(xbar));
      out.final_abs_vbar = std::fmax(out.final_abs_vbar, std::fabs(vbar));
    }
    if (k == n) break;
    const auto o = ctl.Step({s.position_rad, s.velocity_rad_s}, r, pc.period_s);
    EXPECT_EQ(o.status, control::StepStatus::kOk);
    EXPECT_TRUE(plant.ScheduleCommand(o.u_Nm, t));
    (void)plant.AdvancePeriod();
  }
  return out;
}

// Largest rise of V over any interval: max_t (V(t) − min_{s ≤ t} V(s)).
double MaxRise(const std::vector<double>& v) {
  double lowest = v.front(), rise = 0;
  for (double x : v) {
    lowest = std::fmin(lowest, x);
    rise = std::fmax(rise, x - lowest);
  }
  return rise;
}

TEST(Lyapunov, ConfigurationSatisfiesEq7WithDeltaOne) {
  double bound = 0;
  const auto c = GuaranteedConfig(&bound);
  // docs/paper_notes.md: 0.9 × bound = 0.00242.
  EXPECT_NEAR(c.epsilon, 0.00242, 1e-5);
  control::DesignInputs in;
  in.plant = Example2Plant();
  in.controller = c;
  in.reference = Example2Reference();
  in.delta_min = 1.0;
  EXPECT_TRUE(control::CheckDesign(in).epsilon_ok);
}

double MaxIn(const LyapunovRun& r, const std::vector<double>& v, double t0, double t1) {
  double m = 0;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] >= t0 && r.t[i] < t1) m = std::fmax(m, v[i]);
  }
  return m;
}

double ValueAt(const LyapunovRun& r, const std::vector<double>& v, double t) {
  const auto it = std::lower_bound(r.t.begin(), r.t.end(), t - 1e-9);
  return v[static_cast<std::size_t>(it - r.t.begin())];
}

class Lyapunov10k : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    r10_ = new LyapunovRun(Simulate(10000.0, 60.0));
    r20_ = new LyapunovRun(Simulate(20000.0, 20.0));
    std::printf(
        "  Lyapunov (eps = %.5f): V2(0) %.4f, V2(20 s) %.4f (10 kHz) / %.4f (20 kHz),"
        " V2(60 s) %.4f; largest rise %.2e (10 kHz), %.2e (20 kHz);"
        " with (11) as printed %.2e\n",
        r10_->epsilon, r10_->v2.front(), ValueAt(*r10_, r10_->v2, 20.0), r20_->v2.back(),
        r10_->v2.back(), MaxRise(r10_->v2), MaxRise(r20_->v2), MaxRise(r10_->v2_printed));
    for (double w = 0; w < 60; w += 10) {
      std::printf("   [%2.0f,%2.0f) s: max|xbar| %.3e rad, max|xbar_dot| %.3e rad/s\n", w, w + 10,
                  MaxIn(*r10_, r10_->abs_xbar, w, w + 10), MaxIn(*r10_, r10_->abs_vbar, w, w + 10));
    }
  }
  static void TearDownTestSuite() {
    delete r10_;
    delete r20_;
  }
  static LyapunovRun* r10_;
  static LyapunovRun* r20_;
};
LyapunovRun* Lyapunov10k::r10_ = nullptr;
LyapunovRun* Lyapunov10k::r20_ = nullptr;

TEST_F(Lyapunov10k, V2StartsAndEndsAtIndependentFigures) {
  // docs/paper_notes.md (DOP853, 20 s): 7.88 → 2.12. Measured: 7.8844 → 2.1212
  // (10 kHz), 2.1220 (20 kHz).
  EXPECT_NEAR(r10_->v2.front(), 7.88, 0.01);
  EXPECT_NEAR(ValueAt(*r10_, r10_->v2, 20.0), 2.12, 0.02);
  EXPECT_NEAR(r20_->v2.back(), 2.12, 0.02);
}

TEST_F(Lyapunov10k, V2IsNonIncreasingToIntegrationTolerance) {
  // Tolerance: V2 may rise by at most 1e-4 (1.3e-5 of V2(0)) over any
  // interval. Measured largest rise: 1.6e-5 at 10 kHz, 1.7e-8 at 20 kHz:
  // it shrinks with the step, so it is the sampled-data approximation
  // (ZOH + forward-Euler adaptation), not the function rising.
  constexpr double kTolerance = 1e-4;
  EXPECT_LT(MaxRise(r10_->v2), kTolerance);
  EXPECT_LT(MaxRise(r20_->v2), kTolerance);
  EXPECT_LT(MaxRise(r20_->v2), MaxRise(r10_->v2));
  EXPECT_LT(r10_->v2.back(), ValueAt(*r10_, r10_->v2, 20.0));  // keeps falling after 20 s
  // The check discriminates: with (11) as printed (cross term ε σ1 ẋ̄, no m)
  // the same trajectory's "V2" rises by 1.0e-2 (docs/paper_notes.md: up to
  // 1.7e-3 in its run), 100x the tolerance.
  EXPECT_GT(MaxRise(r10_->v2_printed), 10 * kTolerance);
}

TEST_F(Lyapunov10k, TrackingErrorsConvergeTowardZero) {
  // Measured max |x̄| (rad) / max |ẋ̄| (rad/s) per 10 s window:
  //   [0,10) 1.59 / 3.80, [10,20) 0.27 / 0.21, [30,40) 0.053 / 0.020,
  //   [50,60) 0.049 / 0.017.
  // With ε = 0.00242 (150x below Example 2's 0.38) the position error feeds
  // the adaptation only weakly, so the decay is slow after 30 s; the test asks
  // for a monotone envelope and a small final error.
  const auto& r = *r10_;
  const double x0 = MaxIn(r, r.abs_xbar, 0, 10), x1 = MaxIn(r, r.abs_xbar, 10, 20);
  const double x3 = MaxIn(r, r.abs_xbar, 30, 40), x5 = MaxIn(r, r.abs_xbar, 50, 60);
  const double v1 = MaxIn(r, r.abs_vbar, 10, 20), v3 = MaxIn(r, r.abs_vbar, 30, 40);
  const double v5 = MaxIn(r, r.abs_vbar, 50, 60);
  EXPECT_LT(x1, x0);
  EXPECT_LT(x3, x1);
  EXPECT_LT(x5, x3);
  EXPECT_LT(v3, v1);
  EXPECT_LT(v5, v3);
  EXPECT_LT(x5, 0.06);
  EXPECT_LT(v5, 0.025);
  EXPECT_LT(x5, 0.05 * x0);
}

}  // namespace
}  // namespace hil::testing
