// Closed loop with the SP-SD controller in fixed point on the paper's two
// examples: the plant (eq. (1), RK4, zero-order hold, Δ(t), actuator
// saturation T) stays double; only the controller runs in S. Reports RMS x̄
// after 5 s against the double controller (acceptance: fixed <= 2x double,
// never saturating).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "common/control/spsd_controller.hpp"
#include "common/fixed/fixed_scalar_math.hpp"
#include "common/model/reference.hpp"
#include "tests/support/case_name.hpp"

namespace hil::fixed {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Plant {
  double m, f_v, f_c, beta, alpha, torque_limit;
  bool sine;  // g(x) = sin x, else 0
  double Accel(double x, double v, double tau) const {
    const double g = sine ? std::sin(x) : 0.0;
    return (tau - f_v * v - f_c * std::tanh(beta * v) - alpha * g) / m;
  }
};

struct Example {
  const char* name;
  Plant plant;
  control::SpsdConfig<double> config;
  model::ReferenceTrajectory<double> ref;
  double dt_s, duration_s;
  double (*delta)(double t);
};

control::Saturation<double> Tanh(double bound) {
  return control::Saturation<double>{control::SaturationShape::kTanh, bound, 0.5};
}

// The paper's SP-SD tuning of one example: σ1 = tanh(5), σ2 = tanh(2), the
// adaptive channels' tanh bounds and gains.
struct SpsdGains {
  double k1, k2;
  double sigma_a[4], k_a[4];
  double epsilon, beta;
  model::RestoringShape g;
};

control::SpsdConfig<double> Spsd(const SpsdGains& gains) {
  control::SpsdConfig<double> c{};
  c.k1 = gains.k1;
  c.k2 = gains.k2;
  c.sigma1 = Tanh(5);
  c.sigma2 = Tanh(2);
  c.sigma_a = {Tanh(gains.sigma_a[0]), Tanh(gains.sigma_a[1]), Tanh(gains.sigma_a[2]),
               Tanh(gains.sigma_a[3])};
  c.k_a = Eigen::Vector4d(gains.k_a[0], gains.k_a[1], gains.k_a[2], gains.k_a[3]);
  c.epsilon = gains.epsilon;
  c.beta = gains.beta;
  c.g = model::RestoringForce<double>{gains.g, 1.0};
  return c;
}

model::ReferenceTrajectory<double> Sinusoid(double offset_rad, double w_rad_s) {
  model::ReferenceTrajectory<double> ref{};
  ref.shape = model::ReferenceShape::kSinusoid;
  ref.offset_rad = offset_rad;
  ref.amplitude_rad = 1.0;
  ref.angular_frequency_rad_s = w_rad_s;
  return ref;
}

Example Example1() {
  Example e{};
  e.name = "Example 1";
  e.plant = {13e-4, 17e-4, 0.478, 10.78e-4, 0.0, 9.5, false};
  e.config =
      Spsd({75, 0.1, {2, 2, 2, 0}, {20, 15, 20, 0}, 0.25, 10.78e-4, model::RestoringShape::kNone});
  e.ref = Sinusoid(kPi / 4, kPi / 4);
  e.dt_s = 1e-4;
  e.duration_s = 100.0;
  e.delta = [](double t) { return (t >= 30.0 && t < 70.0) ? 0.7 : 1.0; };
  return e;
}

Example Example2() {
  Example e{};
  e.name = "Example 2";
  const double m = 0.55, l = 0.3;
  e.plant = {m * l * l, 0.093, 0.01, 1.0, m * 9.81 * l, 12.0, true};
  e.config = Spsd({15, 5, {2, 2, 2, 2}, {6.5, 10, 8, 5}, 0.38, 1.0, model::RestoringShape::kSine});
  e.ref = Sinusoid(kPi / 2, 2 * kPi / 3);
  e.dt_s = 1e-3;
  e.duration_s = 60.0;
  e.delta = [](double t) {
    if (t >= 10.0 && t < 30.0) return 0.5;
    if (t >= 30.0 && t < 40.0) return 0.8;
    return 1.0;
  };
  return e;
}

struct Result {
  double rms_after_5s = 0.0;
  double max_after_5s = 0.0;
  double peak_u = 0.0;
  double saturated_share = 0.0;
  double max_diff_vs_double = 0.0;  // max |x̄ − x̄_double| over the run [rad]
  std::vector<double> xbar;         // x̄ every period
};

template <typename S>
Result RunLoop(const Example& e) {
  // Host-only test: the trajectory buffer is the one allocation here.
  control::SpsdController<S> ctl(e.config.template Cast<S>());
  const S dt = math::FromDouble<S>(e.dt_s);
  const Plant& p = e.plant;
  double x = 0.0, v = 0.0;
  const long steps = std::lround(e.duration_s / e.dt_s);
  constexpr int kSub = 4;
  double sum_sq = 0.0;
  long n_after = 0, n_sat = 0;
  Result r;
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * e.dt_s;
    const auto rd = e.ref.At(t);
    const control::Measurement<S> meas{math::FromDouble<S>(x), math::FromDouble<S>(v)};
    const control::ReferenceSample<S> ref{math::FromDouble<S>(rd.position_rad),
                                          math::FromDouble<S>(rd.velocity_rad_s),
                                          math::FromDouble<S>(rd.acceleration_rad_s2)};
    const auto out = ctl.Step(meas, ref, dt);
    const double u = math::ToDouble(out.u_Nm);
    const double xbar = x - rd.position_rad;
    r.xbar.push_back(xbar);
    if (t >= 5.0) {
      sum_sq += xbar * xbar;
      r.max_after_5s = std::fmax(r.max_after_5s, std::fabs(xbar));
      ++n_after;
    }
    double tau = e.delta(t) * u;
    if (std::fabs(tau) >= p.torque_limit) ++n_sat;
    tau = std::fmax(-p.torque_limit, std::fmin(p.torque_limit, tau));
    r.peak_u = std::fmax(r.peak_u, std::fabs(u));
    const double h = e.dt_s / kSub;
    for (int s = 0; s < kSub; ++s) {  // RK4, u held over the period
      const double k1x = v, k1v = p.Accel(x, v, tau);
      const double k2x = v + 0.5 * h * k1v, k2v = p.Accel(x + 0.5 * h * k1x, k2x, tau);
      const double k3x = v + 0.5 * h * k2v, k3v = p.Accel(x + 0.5 * h * k2x, k3x, tau);
      const double k4x = v + h * k3v, k4v = p.Accel(x + h * k3x, k4x, tau);
      x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
  }
  r.rms_after_5s = std::sqrt(sum_sq / static_cast<double>(n_after));
  r.saturated_share = static_cast<double>(n_sat) / static_cast<double>(steps);
  return r;
}

void Report(const char* ex, const char* type, Result& r, const Result& ref) {
  for (size_t i = 0; i < r.xbar.size() && i < ref.xbar.size(); ++i) {
    r.max_diff_vs_double = std::fmax(r.max_diff_vs_double, std::fabs(r.xbar[i] - ref.xbar[i]));
  }
  std::printf(
      "%-9s %-6s RMS x̄(t>5s) %.4e rad (%.4fx double)  max %.3e  max|Δx̄ vs double| %.2e  "
      "peak |u| %.2f  sat %.2f%%\n",
      ex, type, r.rms_after_5s, r.rms_after_5s / ref.rms_after_5s, r.max_after_5s,
      r.max_diff_vs_double, r.peak_u, 100.0 * r.saturated_share);
}

struct ClosedLoopCase {
  const char* name;
  Example (*make)();
  double double_rms_bound;  // RMS x̄ after 5 s of the double controller [rad]
};

// The case by its name in failure messages.
void PrintTo(const ClosedLoopCase& c, std::ostream* os) { *os << c.name; }

class FixedClosedLoopTest : public ::testing::TestWithParam<ClosedLoopCase> {};

// Runs the example with each controller scalar and compares with double.
TEST_P(FixedClosedLoopTest, FixedControllerTracksLikeDouble) {
  const Example e = GetParam().make();
  Result d = RunLoop<double>(e);
  Result f = RunLoop<float>(e);
  Result q32 = RunLoop<Q32>(e);
  Result q16 = RunLoop<Q16>(e);
  Report(e.name, "double", d, d);
  Report(e.name, "float", f, d);
  Report(e.name, "Q32", q32, d);
  Report(e.name, "Q16", q16, d);
  EXPECT_LT(d.rms_after_5s, GetParam().double_rms_bound);
  EXPECT_LE(q32.rms_after_5s, 2.0 * d.rms_after_5s);
  EXPECT_EQ(q32.saturated_share, 0.0);
  EXPECT_LE(q32.peak_u, e.plant.torque_limit);
  EXPECT_LE(q32.max_diff_vs_double, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Paper, FixedClosedLoopTest,
                         ::testing::Values(ClosedLoopCase{"Example1", Example1, 2e-4},
                                           ClosedLoopCase{"Example2", Example2, 1e-2}),
                         hil::testing::CaseName());

}  // namespace
}  // namespace hil::fixed
