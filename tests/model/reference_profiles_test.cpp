// The reference shapes beyond the sinusoid and the minimum-jerk move: step,
// ramp, trapezoid, chirp and table. Their ẋ_d, ẍ_d against central
// differences of x_d (and ẋ_d), continuity where the shape promises it,
// Bounds() never exceeded (and reached where tight), the float cast, and the
// table's interpolation and smoothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "common/model/reference.hpp"

namespace hil::model {
namespace {

using Trajectory = ReferenceTrajectory<double>;

Trajectory Step() {
  Trajectory r;
  r.shape = ReferenceShape::kStep;
  r.start_rad = 0.2;
  r.step_rad = -0.7;
  r.t_start_s = 1.5;
  return r;
}

Trajectory Ramp() {
  Trajectory r;
  r.shape = ReferenceShape::kRamp;
  r.start_rad = -0.1;
  r.rate_rad_s = 0.4;
  r.t_start_s = 1.0;
  r.t_end_s = 3.5;
  return r;
}

Trajectory Trapezoid(double goal_rad) {
  Trajectory r;
  r.shape = ReferenceShape::kTrapezoid;
  r.start_rad = 0.3;
  r.goal_rad = goal_rad;
  r.t_start_s = 0.5;
  r.max_velocity_rad_s = 1.0;
  r.max_acceleration_rad_s2 = 2.0;
  return r;
}

Trajectory Chirp() {
  Trajectory r;
  r.shape = ReferenceShape::kChirp;
  r.offset_rad = 0.5;
  r.amplitude_rad = 0.3;
  r.f0_hz = 0.2;
  r.f1_hz = 1.5;
  r.duration_s = 4.0;
  return r;
}

// The instants where a shape's ẋ_d or ẍ_d may jump (differences skip them).
std::vector<double> CornersOf(const Trajectory& r) {
  switch (r.shape) {
    case ReferenceShape::kStep:
      return {r.t_start_s};
    case ReferenceShape::kRamp:
      return {r.t_start_s, r.t_end_s};
    case ReferenceShape::kTrapezoid: {
      // Long move: 0.5 s accelerating, cruise, 0.5 s braking (V = 1, A = 2).
      const double d = std::fabs(r.goal_rad - r.start_rad);
      const double ta = d >= 0.5 ? 0.5 : std::sqrt(d / 2.0);
      const double tc = d >= 0.5 ? (d - 0.5) / 1.0 : 0.0;
      const double t0 = r.t_start_s;
      return {t0, t0 + ta, t0 + ta + tc, t0 + 2 * ta + tc};
    }
    case ReferenceShape::kChirp:
      return {0.0, r.duration_s};
    default:
      return {};
  }
}

bool NearCorner(const Trajectory& r, double t, double h) {
  for (double c : CornersOf(r)) {
    if (std::fabs(t - c) < 2 * h) return true;
  }
  return false;
}

std::vector<Trajectory> Shapes() {
  return {Step(), Ramp(), Trapezoid(2.4), Trapezoid(0.1), Trapezoid(-1.7), Chirp()};
}

TEST(ReferenceProfiles, DerivativesMatchCentralDifferencesAwayFromCorners) {
  const double h = 1e-5;
  for (const auto& r : Shapes()) {
    const ReferenceBounds b = r.Bounds();
    for (double t = 0.0071; t < 8.0; t += 0.0173) {
      if (NearCorner(r, t, h)) continue;
      const auto c = r.At(t), lo = r.At(t - h), hi = r.At(t + h);
      ASSERT_NEAR(c.velocity_rad_s, (hi.position_rad - lo.position_rad) / (2 * h),
                  1e-6 * (1 + b.velocity_rad_s))
          << fields::KeyOf(r.shape) << " t=" << t;
      ASSERT_NEAR(c.acceleration_rad_s2, (hi.velocity_rad_s - lo.velocity_rad_s) / (2 * h),
                  1e-5 * (1 + b.acceleration_rad_s2))
          << fields::KeyOf(r.shape) << " t=" << t;
    }
  }
}

// Position continuous for every shape but the step; velocity continuous for
// the trapezoid and the chirp (their acceleration may step).
TEST(ReferenceProfiles, ContinuousWhereTheShapePromises) {
  const double e = 1e-9;
  for (const auto& r : Shapes()) {
    for (double c : CornersOf(r)) {
      const auto before = r.At(c - e), after = r.At(c + e);
      if (r.shape == ReferenceShape::kStep) {
        EXPECT_DOUBLE_EQ(after.position_rad - before.position_rad, r.step_rad);
        continue;
      }
      EXPECT_NEAR(before.position_rad, after.position_rad, 1e-8) << fields::KeyOf(r.shape) << c;
      if (r.shape == ReferenceShape::kTrapezoid || r.shape == ReferenceShape::kChirp) {
        EXPECT_NEAR(before.velocity_rad_s, after.velocity_rad_s, 1e-7)
            << fields::KeyOf(r.shape) << " t=" << c;
      }
    }
  }
}

TEST(ReferenceProfiles, StepRampAndTrapezoidReachTheirEndsAndHold) {
  const Trajectory s = Step();
  EXPECT_EQ(s.At(1.4999).position_rad, 0.2);
  EXPECT_DOUBLE_EQ(s.At(1.5).position_rad, 0.2 - 0.7);
  EXPECT_EQ(s.At(1.5).velocity_rad_s, 0.0);
  const Trajectory r = Ramp();
  EXPECT_DOUBLE_EQ(r.At(2.0).position_rad, -0.1 + 0.4);
  EXPECT_EQ(r.At(2.0).velocity_rad_s, 0.4);
  EXPECT_DOUBLE_EQ(r.At(50.0).position_rad, -0.1 + 0.4 * 2.5);
  EXPECT_EQ(r.At(50.0).velocity_rad_s, 0.0);
  for (double goal : {2.4, 0.1, -1.7}) {
    const Trajectory t = Trapezoid(goal);
    EXPECT_EQ(t.At(0.2).position_rad, 0.3);
    const auto end = t.At(20.0);
    EXPECT_EQ(end.position_rad, goal);
    EXPECT_EQ(end.velocity_rad_s, 0.0);
    // Velocity never beyond V, acceleration exactly ±A or 0.
    for (double x = 0.0; x < 5.0; x += 1e-3) {
      const auto q = t.At(x);
      ASSERT_LE(std::fabs(q.velocity_rad_s), 1.0 + 1e-12);
      const double a = std::fabs(q.acceleration_rad_s2);
      ASSERT_TRUE(a == 0.0 || a == 2.0) << a;
    }
  }
  // The long move cruises at V; the short one (0.2 rad < V²/A) is a triangle.
  EXPECT_DOUBLE_EQ(Trapezoid(2.4).At(0.5 + 1.0).velocity_rad_s, 1.0);
  EXPECT_LT(std::fabs(Trapezoid(0.1).Bounds().velocity_rad_s), 1.0);
}

TEST(ReferenceProfiles, ChirpSweepsFromF0ToF1ThenHoldsF1) {
  const Trajectory c = Chirp();
  // Instantaneous angular frequency = ẋ / (A cos φ) where cos φ is large:
  // compare zero crossings' spacing instead: half periods near 0 and after D.
  auto crossing_gap = [&c](double from) {
    double first = -1, prev = c.At(from).position_rad - c.offset_rad;
    for (double t = from + 1e-4; t < from + 20; t += 1e-4) {
      const double v = c.At(t).position_rad - c.offset_rad;
      if ((prev < 0) != (v < 0)) {
        if (first < 0) {
          first = t;
        } else {
          return t - first;
        }
      }
      prev = v;
    }
    return -1.0;
  };
  EXPECT_NEAR(crossing_gap(10.0), 0.5 / 1.5, 1e-3) << "after the sweep: the tone f1";
  EXPECT_NEAR(c.At(0.0).position_rad, 0.5, 1e-15);
  EXPECT_NEAR(c.At(0.0).velocity_rad_s, 0.3 * 2 * M_PI * 0.2, 1e-12);
}

TEST(ReferenceProfiles, BoundsAreNeverExceededAndTightWhereAnalytic) {
  for (const auto& r : Shapes()) {
    const ReferenceBounds b = r.Bounds();
    double p = 0, v = 0, a = 0;
    for (double t = 0.0; t <= 12.0; t += 1e-4) {
      const auto s = r.At(t);
      p = std::fmax(p, std::fabs(s.position_rad));
      v = std::fmax(v, std::fabs(s.velocity_rad_s));
      a = std::fmax(a, std::fabs(s.acceleration_rad_s2));
    }
    const char* k = fields::KeyOf(r.shape);
    EXPECT_LE(p, b.position_rad * (1 + 1e-12)) << k;
    EXPECT_LE(v, b.velocity_rad_s * (1 + 1e-12)) << k;
    EXPECT_LE(a, b.acceleration_rad_s2 * (1 + 1e-12)) << k;
    if (r.shape == ReferenceShape::kChirp) continue;  // an upper bound only
    EXPECT_NEAR(p, b.position_rad, 1e-6 * (1 + b.position_rad)) << k;
    EXPECT_NEAR(v, b.velocity_rad_s, 1e-3 * (1 + b.velocity_rad_s)) << k;
    EXPECT_NEAR(a, b.acceleration_rad_s2, 1e-6 * (1 + b.acceleration_rad_s2)) << k;
  }
}

TEST(ReferenceProfiles, FloatCastAgreesWithDouble) {
  for (const auto& r : Shapes()) {
    const auto f = r.Cast<float>();
    for (double t = 0.0; t < 8.0; t += 0.0123) {
      if (NearCorner(r, t, 1e-5)) continue;
      const auto sd = r.At(t);
      const auto sf = f.At(static_cast<float>(t));
      ASSERT_NEAR(static_cast<double>(sf.position_rad), sd.position_rad, 2e-5)
          << fields::KeyOf(r.shape) << " t=" << t;
      ASSERT_NEAR(static_cast<double>(sf.velocity_rad_s), sd.velocity_rad_s, 2e-4)
          << fields::KeyOf(r.shape) << " t=" << t;
    }
  }
}

// Every shape named in a field's `when` list is a shape (a typo would make
// the key unreadable).
TEST(ReferenceProfiles, EveryWhenListNamesKnownShapes) {
  Trajectory r;
  int checked = 0;
  Trajectory::Fields(
      [&checked](const fields::Info& f, auto&) {
        if (f.when == nullptr) return;
        std::string list = f.when;
        std::size_t at = 0;
        while (at < list.size()) {
          std::size_t comma = list.find(',', at);
          if (comma == std::string::npos) comma = list.size();
          std::string name = list.substr(at, comma - at);
          while (!name.empty() && name[0] == ' ') name.erase(0, 1);
          bool known = false;
          for (const auto& n : fields::EnumTable<ReferenceShape>::kNames) {
            known = known || name == n.key;
          }
          EXPECT_TRUE(known) << f.key << ": " << name;
          EXPECT_TRUE(fields::Selects(f.when, name.c_str())) << f.key << ": " << name;
          ++checked;
          at = comma + 1;
        }
        EXPECT_FALSE(fields::Selects(f.when, "minimum")) << "no prefix match";
      },
      r);
  EXPECT_GT(checked, 15);
}

// ---------------------------------------------------------------------------
// The table view.

struct TableRows {
  std::vector<double> t, x, v;
  ReferenceTableView View() const {
    return {t.data(), x.data(), v.data(), static_cast<uint32_t>(t.size())};
  }
};

// x = sin(t) sampled every h on [0, 3], velocities as the loader computes them.
TableRows SineRows(double h) {
  TableRows r;
  for (double t = 0.0; t <= 3.0 + 1e-12; t += h) {
    r.t.push_back(t);
    r.x.push_back(std::sin(t));
  }
  r.v.assign(r.t.size(), 0.0);
  for (std::size_t i = 1; i + 1 < r.t.size(); ++i) {
    r.v[i] = (r.x[i + 1] - r.x[i - 1]) / (r.t[i + 1] - r.t[i - 1]);
  }
  return r;
}

TEST(ReferenceTable, InterpolatesLinearlyAndHoldsOutside) {
  const TableRows rows = SineRows(0.01);
  Trajectory r;
  r.shape = ReferenceShape::kTable;
  r.table = rows.View();
  for (std::size_t i = 0; i + 1 < rows.t.size(); i += 37) {
    EXPECT_EQ(r.At(rows.t[i]).position_rad, rows.x[i]) << "rows exactly";
    const double mid = 0.5 * (rows.t[i] + rows.t[i + 1]);
    EXPECT_NEAR(r.At(mid).position_rad, 0.5 * (rows.x[i] + rows.x[i + 1]), 1e-15);
  }
  EXPECT_EQ(r.At(-1.0).position_rad, 0.0);
  EXPECT_EQ(r.At(100.0).position_rad, rows.x.back());
  EXPECT_EQ(r.At(100.0).velocity_rad_s, 0.0);
  EXPECT_EQ(r.At(100.0).acceleration_rad_s2, 0.0);
}

// Away from the ends (at rest by construction), the smoothed ẋ_d and ẍ_d
// follow cos and −sin to O(h): the derivatives the law needs.
TEST(ReferenceTable, SmoothedDerivativesFollowTheSampledCurve) {
  const TableRows rows = SineRows(0.01);
  Trajectory r;
  r.shape = ReferenceShape::kTable;
  r.table = rows.View();
  for (double t = 0.1; t < 2.9; t += 0.0137) {
    const auto s = r.At(t);
    ASSERT_NEAR(s.position_rad, std::sin(t), 2e-5) << t;
    ASSERT_NEAR(s.velocity_rad_s, std::cos(t), 1e-4) << t;
    ASSERT_NEAR(s.acceleration_rad_s2, -std::sin(t), 2e-2) << t;
  }
  // ẋ_d continuous across every row.
  for (std::size_t i = 1; i + 1 < rows.t.size(); ++i) {
    ASSERT_NEAR(r.At(rows.t[i] - 1e-12).velocity_rad_s, r.At(rows.t[i]).velocity_rad_s, 1e-8);
  }
  const ReferenceBounds b = r.Bounds();
  EXPECT_NEAR(b.position_rad, 1.0, 1e-4);
  EXPECT_NEAR(b.velocity_rad_s, 1.0, 1e-3);
  // The casts keep the view.
  EXPECT_EQ(r.Cast<float>().table.time_s, rows.t.data());
  EXPECT_NEAR(static_cast<double>(r.Cast<float>().At(1.0F).position_rad), std::sin(1.0), 1e-4);
}

TEST(ReferenceTable, EmptyViewIsZeroNeverARead) {
  Trajectory r;
  r.shape = ReferenceShape::kTable;
  const auto s = r.At(1.0);
  EXPECT_EQ(s.position_rad, 0.0);
  EXPECT_EQ(s.velocity_rad_s, 0.0);
}

}  // namespace
}  // namespace hil::model
