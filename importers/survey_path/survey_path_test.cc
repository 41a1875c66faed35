#include "importers/survey_path/survey_path.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

constexpr double kDt = 1e-3;  // Finite-difference step (s).

double Deg(double rad) { return rad * 180.0 / M_PI; }

SurveyPathOptions NoWobble() {
  SurveyPathOptions o;
  o.height_wobble_m = o.sway_m = o.cadence_bob_m = 0.0;
  o.roll_wobble_deg = o.pitch_wobble_deg = o.yaw_wobble_deg = 0.0;
  o.cadence_pitch_deg = 0.0;
  return o;
}

// delta = Rz(yaw) Ry(pitch) Rx(roll), as SurveyPath composes the wobble.
Eigen::Vector3d YawPitchRoll(const Eigen::Quaterniond& delta) {
  const Eigen::Matrix3d r = delta.toRotationMatrix();
  return Eigen::Vector3d(std::atan2(r(1, 0), r(0, 0)), -std::asin(r(2, 0)),
                         std::atan2(r(2, 1), r(2, 2)));
}

double Heading(const Rigid3d& world_from_walker) {
  const Eigen::Vector3d x =
      world_from_walker.rotation * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

double AngleDiff(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * M_PI));
}

TEST(SurveyPath, PassesCoverPatchEdgesWithSpacing) {
  for (const double patch_y : {4.0, 4.5, 0.3}) {
    SurveyPathOptions o = NoWobble();
    o.patch_size_y_m = patch_y;
    const SurveyPath path(o, 1);
    const int n = path.NumPasses();
    ASSERT_GE(n, 2);
    EXPECT_LE(path.PassSpacingM(), o.pass_spacing_m + 1e-12);
    // One pass fewer would exceed the requested spacing.
    if (n > 2) {
      EXPECT_GT(patch_y / (n - 2), o.pass_spacing_m);
    }
    EXPECT_NEAR(path.PassY(0), -0.5 * patch_y, 1e-12);
    EXPECT_NEAR(path.PassY(n - 1), 0.5 * patch_y, 1e-12);

    const auto spans = path.PassTimeSpans();
    ASSERT_EQ(static_cast<int>(spans.size()), n);
    const double x_end = 0.5 * o.patch_size_x_m + o.lead_m;
    for (int i = 0; i < n; ++i) {
      const int dir = path.PassDirection(i);
      const Eigen::Vector3d begin =
          path.NominalWorldFromWalker(spans[i].first).translation;
      const Eigen::Vector3d end =
          path.NominalWorldFromWalker(spans[i].second).translation;
      EXPECT_NEAR(begin.x(), -dir * x_end, 1e-9) << "pass " << i;
      EXPECT_NEAR(end.x(), dir * x_end, 1e-9) << "pass " << i;
      EXPECT_NEAR(begin.y(), path.PassY(i), 1e-9);
      EXPECT_NEAR(end.y(), path.PassY(i), 1e-9);
      EXPECT_NEAR(begin.z(), o.height_m, 1e-12);
      if (i > 0) {
        EXPECT_GT(spans[i].first, spans[i - 1].second);
      }
    }
  }
}

TEST(SurveyPath, DurationAndLength) {
  const SurveyPathOptions o;
  const SurveyPath path(o, 3);
  const int n = path.NumPasses();
  const double lt = path.TurnLengthM();
  EXPECT_NEAR(path.PassLengthM(), o.patch_size_x_m + 2 * o.lead_m, 1e-12);
  EXPECT_NEAR(path.LengthM(), n * path.PassLengthM() + (n - 1) * lt, 1e-9);
  // A curvature-continuous U-turn is longer than the semicircle (pi d / 2)
  // but not absurdly so.
  EXPECT_GT(lt, 0.5 * M_PI * path.PassSpacingM());
  EXPECT_LT(lt, 1.5 * M_PI * path.PassSpacingM());

  // Extra time over walking all of it at speed: each 0 <-> v ramp costs
  // T/2; each v <-> vt ramp T (1 - (v + vt) / 2v); turns are walked at vt.
  const double v = o.speed_mps, vt = o.turn_speed_mps;
  const double expected =
      path.LengthM() / v + o.start_still_s + o.end_still_s + o.start_ramp_s +
      (n - 1) *
          (2 * o.turn_ramp_s * (1 - (v + vt) / (2 * v)) + lt / vt - lt / v);
  EXPECT_NEAR(path.DurationS(), expected, 1e-6);
  EXPECT_NEAR(path.DistanceAt(path.DurationS()), path.LengthM(), 1e-9);
  EXPECT_EQ(path.DistanceAt(0.0), 0.0);

  // The walked horizontal distance matches LengthM().
  double walked = 0.0;
  Eigen::Vector3d prev = path.NominalWorldFromWalker(0.0).translation;
  for (double t = kDt; t <= path.DurationS() + 0.5 * kDt; t += kDt) {
    const Eigen::Vector3d p = path.NominalWorldFromWalker(t).translation;
    walked += (p - prev).head<2>().norm();
    prev = p;
  }
  EXPECT_NEAR(walked, path.LengthM(), 1e-4 * path.LengthM());
}

struct FiniteDifferenceStats {
  double max_speed = 0, max_accel = 0, max_rate = 0, max_angular_accel = 0;
  double max_step = 0;
};

FiniteDifferenceStats Differentiate(const SurveyPath& path) {
  FiniteDifferenceStats s;
  const double duration = path.DurationS();
  Rigid3d p0 = path.WorldFromWalker(0.0), p1 = path.WorldFromWalker(kDt);
  Eigen::Vector3d v_prev = (p1.translation - p0.translation) / kDt;
  Eigen::Vector3d w_prev =
      LogSO3(Eigen::Quaterniond(p0.rotation.conjugate() * p1.rotation)) / kDt;
  for (double t = 2 * kDt; t <= duration + 0.5 * kDt; t += kDt) {
    const Rigid3d p2 = path.WorldFromWalker(t);
    const Eigen::Vector3d v = (p2.translation - p1.translation) / kDt;
    const Eigen::Vector3d w =
        LogSO3(Eigen::Quaterniond(p1.rotation.conjugate() * p2.rotation)) / kDt;
    s.max_step = std::max(s.max_step, (p2.translation - p1.translation).norm());
    s.max_speed = std::max(s.max_speed, v.norm());
    s.max_accel = std::max(s.max_accel, (v - v_prev).norm() / kDt);
    s.max_rate = std::max(s.max_rate, w.norm());
    s.max_angular_accel =
        std::max(s.max_angular_accel, (w - w_prev).norm() / kDt);
    v_prev = v;
    w_prev = w;
    p1 = p2;
  }
  return s;
}

TEST(SurveyPath, NominalMotionIsSmoothAndBounded) {
  const SurveyPathOptions o = NoWobble();
  const SurveyPath path(o, 0);
  const FiniteDifferenceStats s = Differentiate(path);
  // Peak yaw rate in a turn: vt * max curvature (2 pi / turn length).
  const double turn_rate = o.turn_speed_mps * 2 * M_PI / path.TurnLengthM();
  const double accel_bound =
      std::max(0.5 * M_PI * o.speed_mps / o.start_ramp_s,
               0.5 * M_PI * (o.speed_mps - o.turn_speed_mps) / o.turn_ramp_s) +
      o.turn_speed_mps * turn_rate;
  EXPECT_LE(s.max_speed, o.speed_mps * (1 + 1e-6));
  EXPECT_LE(s.max_accel, accel_bound);
  EXPECT_LE(s.max_rate, turn_rate * (1 + 1e-3));
  EXPECT_GT(s.max_rate, 0.9 * turn_rate);
  // Curvature-continuous turns: yaw acceleration stays finite.
  EXPECT_LT(s.max_angular_accel, 5.0);
  std::cout << "nominal: speed " << s.max_speed << " m/s, accel " << s.max_accel
            << " (bound " << accel_bound << ") m/s^2, yaw rate "
            << Deg(s.max_rate) << " deg/s, yaw accel "
            << Deg(s.max_angular_accel) << " deg/s^2\n";
}

TEST(SurveyPath, WobblyMotionIsSmoothAndBounded) {
  const SurveyPathOptions o;
  for (uint64_t seed : {1, 2, 3}) {
    const SurveyPath path(o, seed);
    const FiniteDifferenceStats s = Differentiate(path);
    const double w_max = 2 * M_PI * o.wobble_max_hz;
    const double w_step = 2 * M_PI * o.cadence_hz;
    const double wobble_speed =
        w_max * (o.height_wobble_m + o.sway_m) + w_step * o.cadence_bob_m;
    EXPECT_LE(s.max_speed, 1.5 * o.speed_mps + wobble_speed);
    EXPECT_LE(s.max_step, (1.5 * o.speed_mps + wobble_speed) * kDt);
    EXPECT_LT(s.max_accel, 1.0 +
                               w_max * w_max * (o.height_wobble_m + o.sway_m) +
                               w_step * w_step * o.cadence_bob_m);
    EXPECT_LT(Deg(s.max_rate), 150.0);
    EXPECT_LT(Deg(s.max_angular_accel), 1000.0);
    std::cout << "seed " << seed << ": speed " << s.max_speed << " m/s, accel "
              << s.max_accel << " m/s^2, rate " << Deg(s.max_rate)
              << " deg/s, angular accel " << Deg(s.max_angular_accel)
              << " deg/s^2\n";
  }
}

TEST(SurveyPath, HeadingFollowsTravelDirection) {
  const SurveyPathOptions o = NoWobble();
  const SurveyPath path(o, 0);
  double max_error = 0.0;
  for (double t = 0; t + kDt <= path.DurationS(); t += 0.01) {
    const Eigen::Vector3d d = path.WorldFromWalker(t + kDt).translation -
                              path.WorldFromWalker(t - kDt).translation;
    if (d.norm() < 1e-2 * kDt) continue;  // Standing.
    const Rigid3d pose = path.WorldFromWalker(t);
    max_error =
        std::max(max_error, AngleDiff(Heading(pose), std::atan2(d.y(), d.x())));
    const int pass = path.PassIndexAt(t);
    if (pass >= 0) {
      EXPECT_NEAR(d.x() / d.norm(), path.PassDirection(pass), 1e-12);
      EXPECT_NEAR(pose.translation.y(), path.PassY(pass), 1e-12);
    }
  }
  EXPECT_LT(max_error, 1e-4);  // Central differences in the turns.

  // With wobble the heading stays within the yaw wobble on the passes.
  const SurveyPathOptions wobbly;
  const SurveyPath path2(wobbly, 5);
  for (double t = 0; t <= path2.DurationS(); t += 0.05) {
    const int pass = path2.PassIndexAt(t);
    if (pass < 0) continue;
    const double nominal = path2.PassDirection(pass) > 0 ? 0.0 : M_PI;
    EXPECT_LE(Deg(AngleDiff(Heading(path2.WorldFromWalker(t)), nominal)),
              wobbly.yaw_wobble_deg + 1e-9);
  }
}

TEST(SurveyPath, WobbleWithinOptionsAndPresent) {
  const SurveyPathOptions o;
  for (uint64_t seed : {7, 8}) {
    const SurveyPath path(o, seed);
    Eigen::Vector3d max_t = Eigen::Vector3d::Zero();
    Eigen::Vector3d max_ypr = Eigen::Vector3d::Zero();
    for (double t = 0; t <= path.DurationS(); t += 0.01) {
      const Rigid3d delta =
          path.NominalWorldFromWalker(t).Inverse() * path.WorldFromWalker(t);
      max_t = max_t.cwiseMax(delta.translation.cwiseAbs());
      max_ypr = max_ypr.cwiseMax(YawPitchRoll(delta.rotation).cwiseAbs());
    }
    EXPECT_LT(max_t.x(), 1e-12);  // Sway is purely sideways.
    EXPECT_LE(max_t.y(), o.sway_m + 1e-12);
    EXPECT_LE(max_t.z(), o.height_wobble_m + o.cadence_bob_m + 1e-12);
    EXPECT_LE(Deg(max_ypr[0]), o.yaw_wobble_deg + 1e-9);
    EXPECT_LE(Deg(max_ypr[1]), o.pitch_wobble_deg + o.cadence_pitch_deg + 1e-9);
    EXPECT_LE(Deg(max_ypr[2]), o.roll_wobble_deg + 1e-9);
    // Each channel actually moves.
    EXPECT_GT(max_t.y(), 0.5 * o.sway_m);
    EXPECT_GT(max_t.z(), 0.5 * o.height_wobble_m);
    EXPECT_GT(Deg(max_ypr[0]), 0.5 * o.yaw_wobble_deg);
    EXPECT_GT(Deg(max_ypr[1]), 0.5 * o.pitch_wobble_deg);
    EXPECT_GT(Deg(max_ypr[2]), 0.5 * o.roll_wobble_deg);
    std::cout << "seed " << seed << ": sway " << max_t.y() << " m, dz "
              << max_t.z() << " m, yaw/pitch/roll " << Deg(max_ypr[0]) << "/"
              << Deg(max_ypr[1]) << "/" << Deg(max_ypr[2]) << " deg\n";
  }
  // Zero amplitudes: exactly the nominal path.
  const SurveyPath flat(NoWobble(), 7);
  for (double t = 0; t <= flat.DurationS(); t += 0.37) {
    const Rigid3d delta =
        flat.NominalWorldFromWalker(t).Inverse() * flat.WorldFromWalker(t);
    EXPECT_LT(delta.translation.norm(), 1e-12);
    EXPECT_LT(RotationAngleDeg(delta.rotation), 1e-9);
  }
}

TEST(SurveyPath, DeterministicPerSeed) {
  const SurveyPathOptions o;
  const SurveyPath a(o, 42), b(o, 42), c(o, 43);
  EXPECT_EQ(a.DurationS(), c.DurationS());  // Geometry ignores the seed.
  double max_diff = 0.0;
  for (double t = 0; t <= a.DurationS(); t += 0.5) {
    const Rigid3d pa = a.WorldFromWalker(t), pb = b.WorldFromWalker(t);
    EXPECT_EQ(pa.translation, pb.translation);
    EXPECT_EQ(pa.rotation.coeffs(), pb.rotation.coeffs());
    max_diff = std::max(
        max_diff, (pa.translation - c.WorldFromWalker(t).translation).norm());
  }
  EXPECT_GT(max_diff, 1e-3);
}

TEST(SurveyPath, ClampsTimeAndReportsPasses) {
  const SurveyPath path(SurveyPathOptions(), 1);
  const double d = path.DurationS();
  EXPECT_EQ(path.WorldFromWalker(-3.0).translation,
            path.WorldFromWalker(0.0).translation);
  EXPECT_EQ(path.WorldFromWalker(d + 3.0).translation,
            path.WorldFromWalker(d).translation);
  EXPECT_EQ(path.SpeedAt(-1.0), 0.0);
  EXPECT_EQ(path.SpeedAt(d + 1.0), 0.0);

  EXPECT_EQ(path.PassIndexAt(0.1), -1);      // Standing.
  EXPECT_EQ(path.PassIndexAt(d - 0.1), -1);  // Standing at the end.
  const auto spans = path.PassTimeSpans();
  EXPECT_NEAR(spans.front().first, path.options().start_still_s, 1e-12);
  EXPECT_NEAR(spans.back().second, d - path.options().end_still_s, 1e-9);
  for (int i = 0; i < path.NumPasses(); ++i) {
    EXPECT_EQ(path.PassIndexAt(0.5 * (spans[i].first + spans[i].second)), i);
    if (i + 1 < path.NumPasses()) {
      EXPECT_EQ(path.PassIndexAt(0.5 * (spans[i].second + spans[i + 1].first)),
                -1);
    }
  }
  // The track stays inside the reported box.
  for (double t = 0; t <= d; t += 0.05) {
    const Eigen::Vector2d xy = path.WorldFromWalker(t).translation.head<2>();
    EXPECT_TRUE((xy.array() <= path.MaxXY().array() + 1e-9).all());
    EXPECT_TRUE((xy.array() >= path.MinXY().array() - 1e-9).all());
  }
}

TEST(SurveyPath, IsFast) {
  const SurveyPath path(SurveyPathOptions(), 1);
  const int n = 200000;
  double sum = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    sum += path.WorldFromWalker(path.DurationS() * i / n).translation.z();
  }
  const double us = std::chrono::duration<double, std::micro>(
                        std::chrono::steady_clock::now() - start)
                        .count() /
                    n;
  EXPECT_GT(sum, 0.0);
  EXPECT_LT(us, 20.0);
  std::cout << "WorldFromWalker: " << us << " us per call\n";
}

TEST(SurveyPath, CheckRejectsBadOptions) {
  auto rejects = [](auto modify) {
    SurveyPathOptions o;
    modify(o);
    EXPECT_THROW(SurveyPath(o, 0), Error);
  };
  rejects([](SurveyPathOptions& o) { o.patch_size_x_m = 0; });
  rejects([](SurveyPathOptions& o) { o.patch_size_y_m = -1; });
  rejects([](SurveyPathOptions& o) { o.pass_spacing_m = 0; });
  rejects([](SurveyPathOptions& o) { o.pass_spacing_m = 1e-9; });
  rejects([](SurveyPathOptions& o) { o.speed_mps = 0; });
  rejects([](SurveyPathOptions& o) { o.turn_speed_mps = 0.6; });
  rejects([](SurveyPathOptions& o) { o.start_ramp_s = 0; });
  rejects([](SurveyPathOptions& o) { o.start_still_s = -1; });
  rejects([](SurveyPathOptions& o) { o.height_m = 0; });
  rejects([](SurveyPathOptions& o) { o.sway_m = -0.01; });
  rejects([](SurveyPathOptions& o) { o.yaw_wobble_deg = 45; });
  rejects([](SurveyPathOptions& o) { o.wobble_min_hz = 3.0; });
  rejects([](SurveyPathOptions& o) { o.wobble_components = 0; });
  rejects([](SurveyPathOptions& o) { o.still_wobble_fraction = 2; });
  rejects([](SurveyPathOptions& o) { o.cadence_hz = 0; });
  rejects([](SurveyPathOptions& o) {  // Ramps do not fit the passes.
    o.patch_size_x_m = 0.5;
    o.lead_m = 0.0;
  });
  EXPECT_NO_THROW(SurveyPathOptions().Check());
}

}  // namespace
}  // namespace dcslam
