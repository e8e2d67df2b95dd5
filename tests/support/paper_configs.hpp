// The paper's two examples written out by hand (docs/paper_notes.md), for
// tests that must not depend on the scenario loader. Test-only.
#pragma once

#include <cmath>

#include "common/control/pd_controller.hpp"
#include "common/control/spsd_controller.hpp"
#include "common/control/z00_controller.hpp"
#include "common/model/actuator_model.hpp"
#include "common/model/fault_schedule.hpp"
#include "common/model/reference.hpp"
#include "common/control/control_law.hpp"

namespace hil::testing {

inline constexpr double kPi = 3.14159265358979323846;

inline control::Saturation<double> TanhSat(double bound) {
  return control::Saturation<double>{control::SaturationShape::kTanh, bound, 0.5};
}

// Example 1: gearbox (Table I).
inline model::PlantParams Example1Plant() {
  return model::PlantParams{13e-4, 17e-4,
                            0.478, 10.78e-4,
                            0.0,   model::RestoringForce<double>{model::RestoringShape::kNone, 1.0},
                            9.5};
}

inline control::SpsdConfig<double> Example1Spsd() {
  control::SpsdConfig<double> c;
  c.k1 = 75.0;
  c.k2 = 0.1;
  c.sigma1 = TanhSat(5.0);
  c.sigma2 = TanhSat(2.0);
  c.sigma_a = {TanhSat(2.0), TanhSat(2.0), TanhSat(2.0), TanhSat(0.0)};
  c.k_a << 20.0, 15.0, 20.0, 0.0;
  c.epsilon = 0.25;
  c.beta = 10.78e-4;
  c.g = model::RestoringForce<double>{model::RestoringShape::kNone, 1.0};
  return c;
}

inline model::ReferenceTrajectory<double> Example1Reference() {
  model::ReferenceTrajectory<double> r;
  r.shape = model::ReferenceShape::kSinusoid;
  r.offset_rad = kPi / 4.0;
  r.amplitude_rad = 1.0;
  r.angular_frequency_rad_s = kPi / 4.0;
  return r;
}

// Example 2: pendulum, m L² ẍ + f_v ẋ + f_c tanh(β ẋ) + m g L sin x = τ.
inline model::PlantParams Example2Plant() {
  const double m = 0.55, l = 0.3, g = 9.81;
  return model::PlantParams{
      m * l * l, 0.093,     0.01,
      1.0,       m * g * l, model::RestoringForce<double>{model::RestoringShape::kSine, 1.0},
      12.0};
}

inline control::SpsdConfig<double> Example2Spsd() {
  control::SpsdConfig<double> c;
  c.k1 = 15.0;
  c.k2 = 5.0;
  c.sigma1 = TanhSat(5.0);
  c.sigma2 = TanhSat(2.0);
  c.sigma_a = {TanhSat(2.0), TanhSat(2.0), TanhSat(2.0), TanhSat(2.0)};
  c.k_a << 6.5, 10.0, 8.0, 5.0;
  c.epsilon = 0.38;
  c.beta = 1.0;
  c.g = model::RestoringForce<double>{model::RestoringShape::kSine, 1.0};
  return c;
}

inline control::Z00Config<double> Example2Z00() {
  return control::Z00Config<double>{30.0, 3.0, 20.0, 0.5, 1.0, 1.0, 0.0};
}

inline model::ReferenceTrajectory<double> Example2Reference() {
  model::ReferenceTrajectory<double> r;
  r.shape = model::ReferenceShape::kSinusoid;
  r.offset_rad = kPi / 2.0;
  r.amplitude_rad = 1.0;
  r.angular_frequency_rad_s = 2.0 * kPi / 3.0;
  return r;
}

// PD + feedforward with the exact parameters of a plant.
inline control::PdConfig<double> ExactPd(const model::PlantParams& p, double k1, double k2) {
  control::PdConfig<double> c;
  c.k1 = k1;
  c.k2 = k2;
  c.sigma1 = TanhSat(5.0);
  c.sigma2 = TanhSat(2.0);
  c.theta_nominal << p.inertia_kg_m2, p.viscous_Nm_s_rad, p.coulomb_Nm, p.alpha_Nm;
  c.beta = p.beta_s_rad;
  c.g = p.g;
  return c;
}

// The firmware control law on Example 2 at 1 kHz, with `kind` selected.
inline control::ControlLawConfig Example2Law(control::ControllerKind kind) {
  control::ControlLawConfig lc;
  lc.kind = kind;
  lc.spsd = Example2Spsd();
  lc.z00 = Example2Z00();
  lc.pd = ExactPd(Example2Plant(), 15.0, 5.0);
  lc.reference = Example2Reference();
  lc.period_s = 1e-3;
  return lc;
}

}  // namespace hil::testing
