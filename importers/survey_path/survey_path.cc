#include "importers/survey_path/survey_path.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

constexpr int kTurnTableIntervals = 512;
constexpr int kMaxPasses = 10000;

double DegToRad(double deg) { return deg * M_PI / 180.0; }

// Heading fraction along the unit U-turn: g(0) = 0, g(1) = 1, g' = 1 - cos
// (zero curvature at both ends), g(1 - u) = 1 - g(u) (so the turn returns
// to the x where it started).
double TurnHeadingFraction(double u) {
  return u - std::sin(2.0 * M_PI * u) / (2.0 * M_PI);
}

Eigen::Vector2d UnitTurnTangent(double u) {
  const double heading = M_PI * TurnHeadingFraction(u);
  return Eigen::Vector2d(std::cos(heading), std::sin(heading));
}

int NumPassesFor(const SurveyPathOptions& o) {
  const double intervals =
      std::ceil(o.patch_size_y_m / o.pass_spacing_m - 1e-9);
  return static_cast<int>(std::max(1.0, intervals)) + 1;
}

// Raised-cosine blend from v0 to v1 over dt: distance and speed at tau.
void BlendAt(double tau, double dt, double v0, double v1, double* s,
             double* v) {
  if (dt <= 0.0) {
    *s = 0.0;
    *v = v1;
    return;
  }
  const double a = M_PI * tau / dt;
  *s = v0 * tau + 0.5 * (v1 - v0) * (tau - dt / M_PI * std::sin(a));
  *v = v0 + 0.5 * (v1 - v0) * (1.0 - std::cos(a));
}

uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace

SeededRandom::SeededRandom(uint64_t seed, uint64_t stream)
    : rng_(SplitMix64(seed ^ SplitMix64(stream))) {}

double SeededRandom::Uniform(double lo, double hi) {
  const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

double SeededRandom::Normal() {
  const double u1 = 1.0 - Uniform(0.0, 1.0);  // (0, 1]: log is finite.
  const double u2 = Uniform(0.0, 1.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

void SurveyPathOptions::Check() const {
  DCSLAM_CHECK(patch_size_x_m > 0 && patch_size_y_m > 0,
               "SurveyPath.patch_size_x_m/patch_size_y_m must be > 0 (got "
                   << patch_size_x_m << ", " << patch_size_y_m << ")");
  DCSLAM_CHECK(pass_spacing_m > 0, "SurveyPath.pass_spacing_m must be > 0 (got "
                                       << pass_spacing_m << ")");
  DCSLAM_CHECK(patch_size_y_m / pass_spacing_m < kMaxPasses,
               "SurveyPath: more than " << kMaxPasses << " passes");
  DCSLAM_CHECK(lead_m >= 0,
               "SurveyPath.lead_m must be >= 0 (got " << lead_m << ")");
  DCSLAM_CHECK(
      speed_mps > 0 && speed_mps <= 5.0,
      "SurveyPath.speed_mps must be in (0, 5] (got " << speed_mps << ")");
  DCSLAM_CHECK(turn_speed_mps > 0 && turn_speed_mps <= speed_mps,
               "SurveyPath.turn_speed_mps must be in (0, speed_mps] (got "
                   << turn_speed_mps << ")");
  DCSLAM_CHECK(start_ramp_s > 0 && turn_ramp_s > 0,
               "SurveyPath.start_ramp_s and turn_ramp_s must be > 0 (got "
                   << start_ramp_s << ", " << turn_ramp_s << ")");
  DCSLAM_CHECK(start_still_s >= 0 && end_still_s >= 0,
               "SurveyPath.start_still_s/end_still_s must be >= 0");
  DCSLAM_CHECK(height_m > 0,
               "SurveyPath.height_m must be > 0 (got " << height_m << ")");
  DCSLAM_CHECK(height_wobble_m >= 0 && sway_m >= 0 && roll_wobble_deg >= 0 &&
                   pitch_wobble_deg >= 0 && yaw_wobble_deg >= 0 &&
                   cadence_bob_m >= 0 && cadence_pitch_deg >= 0,
               "SurveyPath wobble amplitudes must be >= 0");
  DCSLAM_CHECK(
      roll_wobble_deg + pitch_wobble_deg + yaw_wobble_deg + cadence_pitch_deg <=
          30.0,
      "SurveyPath: wobble angles are too large (sum > 30 deg)");
  DCSLAM_CHECK(height_wobble_m + cadence_bob_m < 0.5 * height_m,
               "SurveyPath: height wobble must stay below half the height");
  DCSLAM_CHECK(wobble_min_hz > 0 && wobble_min_hz <= wobble_max_hz &&
                   wobble_max_hz <= 10.0,
               "SurveyPath: need 0 < wobble_min_hz <= wobble_max_hz <= 10 (got "
                   << wobble_min_hz << ", " << wobble_max_hz << ")");
  DCSLAM_CHECK(wobble_components >= 1 && wobble_components <= 16,
               "SurveyPath.wobble_components must be in [1, 16] (got "
                   << wobble_components << ")");
  DCSLAM_CHECK(still_wobble_fraction >= 0 && still_wobble_fraction <= 1,
               "SurveyPath.still_wobble_fraction must be in [0, 1]");
  DCSLAM_CHECK(
      cadence_hz > 0 && cadence_hz <= 5.0,
      "SurveyPath.cadence_hz must be in (0, 5] (got " << cadence_hz << ")");
  // The speed ramps must fit on the straight passes.
  const double pass_length = patch_size_x_m + 2.0 * lead_m;
  const double v = speed_mps, vt = turn_speed_mps;
  double ramps = 0.5 * v * start_ramp_s + 0.5 * (v + vt) * turn_ramp_s;
  if (NumPassesFor(*this) > 2) ramps = std::max(ramps, (v + vt) * turn_ramp_s);
  DCSLAM_CHECK(ramps <= pass_length,
               "SurveyPath: speed ramps need "
                   << ramps << " m but a pass is only " << pass_length
                   << " m (increase lead_m or shorten the ramps)");
}

SurveyPath::SurveyPath(const SurveyPathOptions& options, uint64_t seed)
    : options_(options) {
  options_.Check();
  num_passes_ = NumPassesFor(options_);
  spacing_m_ = options_.patch_size_y_m / (num_passes_ - 1);
  pass_length_m_ = options_.patch_size_x_m + 2.0 * options_.lead_m;
  BuildTurnTable();
  turn_length_m_ = spacing_m_ / turn_width_;
  length_m_ = num_passes_ * pass_length_m_ + (num_passes_ - 1) * turn_length_m_;
  BuildSpeedProfile();
  DrawWobble(seed);
}

void SurveyPath::BuildTurnTable() {
  // Integrate the unit tangent with composite Simpson per table interval.
  const int n = kTurnTableIntervals;
  const double h = 1.0 / n;
  constexpr int kSub = 8;
  turn_xy_.assign(n + 1, Eigen::Vector2d::Zero());
  for (int j = 0; j < n; ++j) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int k = 0; k <= kSub; ++k) {
      const double w = (k == 0 || k == kSub) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      sum += w * UnitTurnTangent((j + static_cast<double>(k) / kSub) * h);
    }
    turn_xy_[j + 1] = turn_xy_[j] + sum * (h / kSub / 3.0);
  }
  turn_width_ = turn_xy_[n].y();
}

void SurveyPath::UnitTurnAt(double u, Eigen::Vector2d* xy) const {
  // Cubic Hermite with the exact tangent: error ~1e-13 of the turn length.
  const int n = kTurnTableIntervals;
  u = std::clamp(u, 0.0, 1.0);
  const int j = std::min(static_cast<int>(u * n), n - 1);
  const double h = 1.0 / n;
  const double tau = u * n - j;
  const double t2 = tau * tau, t3 = t2 * tau;
  *xy = (2 * t3 - 3 * t2 + 1) * turn_xy_[j] +
        (t3 - 2 * t2 + tau) * h * UnitTurnTangent(j * h) +
        (-2 * t3 + 3 * t2) * turn_xy_[j + 1] +
        (t3 - t2) * h * UnitTurnTangent((j + 1) * h);
}

void SurveyPath::AddSegment(double dt, double v0, double v1, int pass) {
  if (dt <= 0.0) return;
  SpeedSegment seg;
  if (!segments_.empty()) {
    const SpeedSegment& prev = segments_.back();
    seg.t0 = prev.t0 + prev.dt;
    seg.s0 = prev.s0 + 0.5 * (prev.v0 + prev.v1) * prev.dt;
  }
  seg.dt = dt;
  seg.v0 = v0;
  seg.v1 = v1;
  seg.pass = pass;
  segments_.push_back(seg);
}

void SurveyPath::BuildSpeedProfile() {
  const SurveyPathOptions& o = options_;
  const double v = o.speed_mps, vt = o.turn_speed_mps;
  AddSegment(o.start_still_s, 0.0, 0.0, -1);
  for (int i = 0; i < num_passes_; ++i) {
    const bool first = i == 0, last = i == num_passes_ - 1;
    const double v_in = first ? 0.0 : vt, v_out = last ? 0.0 : vt;
    const double t_in = first ? o.start_ramp_s : o.turn_ramp_s;
    const double t_out = last ? o.start_ramp_s : o.turn_ramp_s;
    const double cruise =
        pass_length_m_ - 0.5 * (v_in + v) * t_in - 0.5 * (v + v_out) * t_out;
    AddSegment(t_in, v_in, v, i);
    AddSegment(cruise / v, v, v, i);
    AddSegment(t_out, v, v_out, i);
    if (!last) AddSegment(turn_length_m_ / vt, vt, vt, -1);
  }
  AddSegment(o.end_still_s, 0.0, 0.0, -1);
  const SpeedSegment& end = segments_.back();
  duration_s_ = end.t0 + end.dt;
}

void SurveyPath::DrawWobble(uint64_t seed) {
  const SurveyPathOptions& o = options_;
  SeededRandom rng(seed, /*stream=*/1);
  const double amplitudes[kNumChannels] = {
      o.height_wobble_m, o.sway_m, DegToRad(o.roll_wobble_deg),
      DegToRad(o.pitch_wobble_deg), DegToRad(o.yaw_wobble_deg)};
  const double log_lo = std::log(o.wobble_min_hz);
  const double log_hi = std::log(o.wobble_max_hz);
  // Draw everything even for disabled channels so that changing one
  // amplitude leaves the others' motion unchanged.
  for (int c = 0; c < kNumChannels; ++c) {
    std::vector<Sinusoid>& parts = wobble_[c];
    parts.resize(o.wobble_components);
    double weight_sum = 0.0;
    for (Sinusoid& p : parts) {
      p.omega = 2.0 * M_PI * std::exp(rng.Uniform(log_lo, log_hi));
      p.phase = rng.Uniform(0.0, 2.0 * M_PI);
      p.amplitude = rng.Uniform(0.5, 1.0);
      weight_sum += p.amplitude;
    }
    // Weights sum to one, so |channel| <= its amplitude.
    for (Sinusoid& p : parts) p.amplitude *= amplitudes[c] / weight_sum;
  }
  cadence_phase_ = rng.Uniform(0.0, 2.0 * M_PI);
}

SurveyPath::Motion SurveyPath::MotionAt(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  auto it = std::upper_bound(
      segments_.begin(), segments_.end(), t,
      [](double value, const SpeedSegment& seg) { return value < seg.t0; });
  const SpeedSegment& seg = *(it == segments_.begin() ? it : it - 1);
  const double tau = std::clamp(t - seg.t0, 0.0, seg.dt);
  Motion m;
  BlendAt(tau, seg.dt, seg.v0, seg.v1, &m.s, &m.v);
  m.s = std::clamp(seg.s0 + m.s, 0.0, length_m_);
  m.pass = seg.pass;
  return m;
}

void SurveyPath::TrackAt(double s, Eigen::Vector2d* xy, double* heading) const {
  const double period = pass_length_m_ + turn_length_m_;
  s = std::clamp(s, 0.0, length_m_);
  const int i = std::min(static_cast<int>(s / period), num_passes_ - 1);
  const double r = s - i * period;
  const double dir = PassDirection(i);
  const double x_end = 0.5 * pass_length_m_;
  const double pass_heading = dir > 0 ? 0.0 : M_PI;
  if (i == num_passes_ - 1 || r <= pass_length_m_) {
    const double along = std::min(r, pass_length_m_);
    *xy = Eigen::Vector2d(dir * (along - x_end), PassY(i));
    *heading = pass_heading;
    return;
  }
  // U-turn: the unit turn scaled, mirrored for right turns (dir < 0 turns
  // clockwise) and rotated to the pass heading.
  const double u = (r - pass_length_m_) / turn_length_m_;
  Eigen::Vector2d unit;
  UnitTurnAt(u, &unit);
  const Eigen::Vector2d local(turn_length_m_ * unit.x(),
                              dir * turn_length_m_ * unit.y());
  *xy = Eigen::Vector2d(dir * x_end, PassY(i)) +
        Eigen::Rotation2Dd(pass_heading) * local;
  *heading = pass_heading + dir * M_PI * TurnHeadingFraction(u);
}

double SurveyPath::PassY(int pass) const {
  return -0.5 * options_.patch_size_y_m + pass * spacing_m_;
}

double SurveyPath::Wobble(Channel channel, double t_s) const {
  double sum = 0.0;
  for (const Sinusoid& p : wobble_[channel]) {
    sum += p.amplitude * std::sin(p.omega * t_s + p.phase);
  }
  return sum;
}

Rigid3d SurveyPath::NominalWorldFromWalker(double t_s) const {
  Eigen::Vector2d xy;
  double heading;
  TrackAt(MotionAt(t_s).s, &xy, &heading);
  return Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(xy.x(), xy.y(), options_.height_m));
}

Rigid3d SurveyPath::WorldFromWalker(double t_s) const {
  const SurveyPathOptions& o = options_;
  const double t = std::clamp(t_s, 0.0, duration_s_);
  const Motion m = MotionAt(t);
  Eigen::Vector2d xy;
  double heading;
  TrackAt(m.s, &xy, &heading);

  const double speed_ratio = std::min(m.v / o.speed_mps, 1.0);
  const double envelope =
      o.still_wobble_fraction + (1.0 - o.still_wobble_fraction) * speed_ratio;
  // Step phase follows the distance walked, so the bob stops with the feet.
  const double step =
      2.0 * M_PI * o.cadence_hz * m.s / o.speed_mps + cadence_phase_;
  const double dz = envelope * Wobble(kHeight, t) +
                    o.cadence_bob_m * speed_ratio * std::cos(step);
  const double sway = envelope * Wobble(kSway, t);
  const double roll = envelope * Wobble(kRoll, t);
  const double pitch =
      envelope * Wobble(kPitch, t) +
      DegToRad(o.cadence_pitch_deg) * speed_ratio * std::sin(step);
  const double yaw = envelope * Wobble(kYaw, t);

  const Eigen::Vector2d left(-std::sin(heading), std::cos(heading));
  const Eigen::Vector2d p = xy + sway * left;
  const Eigen::Quaterniond rotation =
      Eigen::AngleAxisd(heading + yaw, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return Rigid3d(rotation.normalized(),
                 Eigen::Vector3d(p.x(), p.y(), o.height_m + dz));
}

double SurveyPath::DistanceAt(double t_s) const { return MotionAt(t_s).s; }

double SurveyPath::SpeedAt(double t_s) const { return MotionAt(t_s).v; }

int SurveyPath::PassIndexAt(double t_s) const { return MotionAt(t_s).pass; }

std::vector<std::pair<double, double>> SurveyPath::PassTimeSpans() const {
  std::vector<std::pair<double, double>> spans(num_passes_, {-1.0, -1.0});
  for (const SpeedSegment& seg : segments_) {
    if (seg.pass < 0) continue;
    auto& span = spans[seg.pass];
    if (span.first < 0) span.first = seg.t0;
    span.second = seg.t0 + seg.dt;
  }
  return spans;
}

Eigen::Vector2d SurveyPath::MinXY() const { return -MaxXY(); }

Eigen::Vector2d SurveyPath::MaxXY() const {
  // The turn reaches furthest out at its midpoint (heading pi/2).
  Eigen::Vector2d mid;
  UnitTurnAt(0.5, &mid);
  const double x = 0.5 * pass_length_m_ + turn_length_m_ * mid.x();
  return Eigen::Vector2d(x + options_.sway_m,
                         0.5 * options_.patch_size_y_m + options_.sway_m);
}

}  // namespace dcslam
