// The walking motion of a simulated dual-camera survey: a person carries the
// rig over a rectangular patch in a lawn-mower (boustrophedon) pattern.
//
// World frame: z up, ground datum z = 0, patch centred at the origin with
// extent patch_size_x_m by patch_size_y_m. Walker frame: x forward
// (direction of travel), y left, z up, origin at the localization camera
// (cam0) centre.
//
// Passes run along world x (pass 0 towards +x at y = -Y/2, then alternating)
// and are extended by lead_m beyond both patch ends. Consecutive passes are
// joined by curvature-continuous U-turns: the heading turns by pi along the
// turn with curvature (1 - cos) shaped in arc length, so curvature, yaw rate
// and lateral acceleration are zero at both ends and continuous throughout
// (a semicircle would make the yaw rate jump). Speed changes (start, stop,
// slowing for turns) are raised-cosine blends, so acceleration is continuous.
//
// Hand-carry wobble: height, sway, roll, pitch and yaw are each a sum of a
// few sinusoids with seeded frequencies and phases; a walking-cadence bob
// (height and pitch nod) is phase-locked to the distance walked. Amplitudes
// are peak bounds. While walking the wobble has its full amplitude; it
// shrinks to still_wobble_fraction when standing (people still sway a bit).
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"

namespace dcslam {

// Seeded random numbers that are identical on every standard library
// (std::*_distribution is implementation-defined). `stream` decorrelates
// users of the same seed (path wobble, rig priors, clock jitter).
class SeededRandom {
 public:
  SeededRandom(uint64_t seed, uint64_t stream);
  double Uniform(double lo, double hi);  // [lo, hi)
  double Normal();                       // Standard normal (Box-Muller).

 private:
  std::mt19937_64 rng_;
};

struct SurveyPathOptions {
  // Surveyed patch and pattern.
  double patch_size_x_m = 6.0;  // Along the passes.
  double patch_size_y_m = 4.0;  // Across; first/last pass on its edges.
  double pass_spacing_m = 0.8;  // Upper bound; actual = Y / (passes - 1).
  double lead_m = 1.0;          // Straight run beyond each patch end.

  // Speed profile.
  double speed_mps = 0.5;       // Walking speed on the passes.
  double turn_speed_mps = 0.3;  // Walkers slow down for U-turns.
  double start_ramp_s = 2.0;    // 0 -> speed at the start (and back at end).
  double turn_ramp_s = 1.0;     // speed <-> turn speed around each turn.
  double start_still_s = 0.5;   // Standing before walking off.
  double end_still_s = 0.5;     // Standing after stopping.

  // Rig height (cam0 centre) above the datum.
  double height_m = 1.1;

  // Wobble peak amplitudes (0 disables each).
  double height_wobble_m = 0.015;
  double sway_m = 0.02;  // Lateral, along walker y.
  double roll_wobble_deg = 1.5;
  double pitch_wobble_deg = 1.5;
  double yaw_wobble_deg = 2.0;
  double wobble_min_hz = 0.2;  // Frequencies are log-uniform in this band.
  double wobble_max_hz = 2.0;
  int wobble_components = 3;            // Sinusoids per wobble channel.
  double still_wobble_fraction = 0.25;  // Wobble scale when standing.

  // Walking-cadence bob, scaled by speed / speed_mps.
  double cadence_hz = 1.8;  // Steps per second at speed_mps.
  double cadence_bob_m = 0.008;
  double cadence_pitch_deg = 0.3;

  void Check() const;
};

class SurveyPath {
 public:
  // Throws dcslam::Error if the options are invalid (options.Check()).
  SurveyPath(const SurveyPathOptions& options, uint64_t seed);

  const SurveyPathOptions& options() const { return options_; }
  double DurationS() const { return duration_s_; }
  double LengthM() const { return length_m_; }  // Nominal horizontal path.
  int NumPasses() const { return num_passes_; }
  double PassSpacingM() const { return spacing_m_; }
  double TurnLengthM() const { return turn_length_m_; }
  double PassLengthM() const { return pass_length_m_; }  // Including leads.
  double PassY(int pass) const;                          // World y of a pass.
  int PassDirection(int pass) const { return pass % 2 == 0 ? 1 : -1; }

  // The rig pose at t seconds from the start; t is clamped to
  // [0, DurationS()]. Pure function of (options, seed, t).
  Rigid3d WorldFromWalker(double t_s) const;
  // The same without wobble: on the ground track at height_m, heading
  // along the travel direction.
  Rigid3d NominalWorldFromWalker(double t_s) const;
  // Nominal arc length walked and horizontal speed at t.
  double DistanceAt(double t_s) const;
  double SpeedAt(double t_s) const;

  // Pass walked at t (including its leads and speed ramps), or -1 while
  // turning or standing.
  int PassIndexAt(double t_s) const;
  // [begin, end] times of each pass, in pass order.
  std::vector<std::pair<double, double>> PassTimeSpans() const;

  // A box (symmetric about the origin) enclosing the horizontal track,
  // enlarged by the sway amplitude.
  Eigen::Vector2d MinXY() const;
  Eigen::Vector2d MaxXY() const;

 private:
  // A piece of the speed profile: speed blends from v0 to v1 over dt with a
  // raised cosine (constant if v0 == v1).
  struct SpeedSegment {
    double t0 = 0.0, dt = 0.0, s0 = 0.0, v0 = 0.0, v1 = 0.0;
    int pass = -1;  // -1: turning or standing.
  };
  struct Motion {
    double s = 0.0, v = 0.0;
    int pass = -1;
  };
  struct Sinusoid {
    double amplitude = 0.0, omega = 0.0, phase = 0.0;
  };
  enum Channel { kHeight, kSway, kRoll, kPitch, kYaw, kNumChannels };

  void BuildTurnTable();
  void BuildSpeedProfile();
  void AddSegment(double dt, double v0, double v1, int pass);
  void DrawWobble(uint64_t seed);
  Motion MotionAt(double t_s) const;
  // Horizontal position and heading at arc length s.
  void TrackAt(double s, Eigen::Vector2d* xy, double* heading) const;
  void UnitTurnAt(double u, Eigen::Vector2d* xy) const;
  double Wobble(Channel channel, double t_s) const;

  SurveyPathOptions options_;
  int num_passes_ = 0;
  double spacing_m_ = 0.0;
  double pass_length_m_ = 0.0;
  double turn_length_m_ = 0.0;
  double length_m_ = 0.0;
  double duration_s_ = 0.0;
  double cadence_phase_ = 0.0;
  std::vector<SpeedSegment> segments_;
  // Unit U-turn (length 1, heading 0 -> pi, turning left), sampled for
  // cubic Hermite interpolation; turn_width_ is its lateral displacement.
  std::vector<Eigen::Vector2d> turn_xy_;
  double turn_width_ = 0.0;
  std::array<std::vector<Sinusoid>, kNumChannels> wobble_;
};

}  // namespace dcslam
