#include "importers/simulator/objects.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "colmap_ext/util/check.h"
#include "importers/simulator/procedural.h"
#include "importers/simulator/terrain.h"

namespace dcslam {
namespace {

Shape MakeShape(ShapeKind kind, SurfaceKind surface,
                const Eigen::Vector3d& center, const Eigen::Vector3d& radii,
                const Eigen::Vector3f& color, uint64_t seed) {
  Shape s;
  s.kind = kind;
  s.surface = surface;
  s.center = center;
  s.radii = radii;
  s.color = color;
  s.seed = seed;
  if (kind == ShapeKind::kCylinder) {
    s.bound_center = center + Eigen::Vector3d(0, 0, 0.5 * radii.z());
    s.bound_radius = std::hypot(radii.x(), 0.5 * radii.z());
  } else {
    s.bound_center = center;
    s.bound_radius = radii.maxCoeff();
  }
  return s;
}

// A point outside the patch's clearance box, between the box and max_r.
Eigen::Vector2d SampleOutside(std::mt19937_64* rng, double half_x,
                              double half_y, double clearance, double min_r,
                              double max_r) {
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  // Area-uniform radius.
  std::uniform_real_distribution<double> r2(min_r * min_r, max_r * max_r);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double a = angle(*rng), r = std::sqrt(r2(*rng));
    const Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
    if (std::abs(p.x()) > half_x + clearance ||
        std::abs(p.y()) > half_y + clearance) {
      return p;
    }
  }
  return Eigen::Vector2d(half_x + clearance + max_r, 0.0);
}

}  // namespace

void ObjectOptions::Check() const {
  DCSLAM_CHECK(num_trees >= 0 && num_trees <= 500 && num_bushes >= 0 &&
                   num_bushes <= 1000 && num_posts >= 0 && num_posts <= 500,
               "Objects.num_trees/num_bushes/num_posts out of range");
  DCSLAM_CHECK(clearance_m >= 0.0,
               "Objects.clearance_m must be >= 0, got " << clearance_m);
  DCSLAM_CHECK(
      max_distance_m > 5.0 && max_distance_m <= 75.0,
      "Objects.max_distance_m must be in (5, 75], got " << max_distance_m);
}

std::vector<Shape> PlaceObjects(const ObjectOptions& options, uint64_t seed,
                                double half_x, double half_y,
                                const Terrain& terrain) {
  options.Check();
  std::mt19937_64 rng(HashCombine(seed, 0x0b1ec75));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double inner = std::hypot(half_x, half_y);
  std::vector<Shape> shapes;
  auto ground = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector3d(p.x(), p.y(), terrain.Height(p.x(), p.y()));
  };
  for (int i = 0; i < options.num_trees; ++i) {
    const Eigen::Vector2d p =
        SampleOutside(&rng, half_x, half_y, options.clearance_m + 2.5,
                      inner + 4.0, options.max_distance_m);
    const double trunk_r = 0.08 + 0.2 * unit(rng);
    const double trunk_h = 1.5 + 2.5 * unit(rng);
    const double crown_r = 1.2 + 2.0 * unit(rng);
    const double crown_v = crown_r * (0.8 + 0.7 * unit(rng));
    const Eigen::Vector3d base = ground(p);
    const Eigen::Vector3f bark(0.18f + 0.1f * unit(rng), 0.14f, 0.1f);
    shapes.push_back(MakeShape(ShapeKind::kCylinder, SurfaceKind::kBark, base,
                               {trunk_r, trunk_r, trunk_h + crown_v * 0.5},
                               bark, rng()));
    const Eigen::Vector3f leaf(0.06f + 0.06f * unit(rng),
                               0.16f + 0.1f * unit(rng), 0.05f);
    shapes.push_back(MakeShape(
        ShapeKind::kEllipsoid, SurfaceKind::kFoliage,
        base + Eigen::Vector3d(0, 0, trunk_h + 0.8 * crown_v),
        {crown_r, crown_r * (0.85 + 0.3 * unit(rng)), crown_v}, leaf, rng()));
  }
  for (int i = 0; i < options.num_bushes; ++i) {
    const Eigen::Vector2d p =
        SampleOutside(&rng, half_x, half_y, options.clearance_m, inner + 1.0,
                      0.5 * options.max_distance_m);
    const double r = 0.25 + 0.6 * unit(rng);
    const Eigen::Vector3f leaf(0.08f + 0.08f * unit(rng),
                               0.15f + 0.12f * unit(rng),
                               0.05f + 0.04f * unit(rng));
    shapes.push_back(MakeShape(ShapeKind::kEllipsoid, SurfaceKind::kFoliage,
                               ground(p) + Eigen::Vector3d(0, 0, 0.5 * r),
                               {r, r * (0.7 + 0.6 * unit(rng)), r * 0.8}, leaf,
                               rng()));
  }
  // Posts stand along the patch border like survey stakes or a fence, close
  // enough to give the stereo camera near structure.
  for (int i = 0; i < options.num_posts; ++i) {
    const double s = unit(rng) * 4.0;
    const int side = static_cast<int>(s);
    const double f = 2.0 * (s - side) - 1.0;
    const double off = options.clearance_m + 0.3 + 1.5 * unit(rng);
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    if (side == 0) p = {f * (half_x + off), half_y + off};
    if (side == 1) p = {f * (half_x + off), -half_y - off};
    if (side == 2) p = {half_x + off, f * (half_y + off)};
    if (side >= 3) p = {-half_x - off, f * (half_y + off)};
    const double r = 0.035 + 0.025 * unit(rng);
    const Eigen::Vector3f wood(0.35f + 0.15f * unit(rng),
                               0.27f + 0.1f * unit(rng), 0.18f);
    shapes.push_back(MakeShape(ShapeKind::kCylinder, SurfaceKind::kWood,
                               ground(p) - Eigen::Vector3d(0, 0, 0.1),
                               {r, r, 1.1 + 0.5 * unit(rng)}, wood, rng()));
  }
  return shapes;
}

bool IntersectShape(const Shape& shape, const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& dir, ShapeHit* hit) {
  constexpr double kMinT = 1e-6;
  if (shape.kind == ShapeKind::kEllipsoid) {
    const Eigen::Vector3d o =
        (origin - shape.center).cwiseQuotient(shape.radii);
    const Eigen::Vector3d d = dir.cwiseQuotient(shape.radii);
    const double a = d.squaredNorm(), b = o.dot(d), c = o.squaredNorm() - 1.0;
    const double disc = b * b - a * c;
    if (disc < 0.0) return false;
    const double sq = std::sqrt(disc);
    double t = (-b - sq) / a;
    if (t <= kMinT) t = (-b + sq) / a;
    if (t <= kMinT || t >= hit->t) return false;
    const Eigen::Vector3d q = o + t * d;
    hit->t = t;
    hit->normal = q.cwiseQuotient(shape.radii).normalized();
    return true;
  }
  // Vertical cylinder with a top cap.
  const double r = shape.radii.x(), h = shape.radii.z();
  const Eigen::Vector2d o(origin.x() - shape.center.x(),
                          origin.y() - shape.center.y());
  const Eigen::Vector2d d(dir.x(), dir.y());
  const double a = d.squaredNorm();
  bool found = false;
  if (a > 1e-12) {
    const double b = o.dot(d), c = o.squaredNorm() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = origin.z() + t * dir.z() - shape.center.z();
      if (t > kMinT && t < hit->t && z >= 0.0 && z <= h) {
        hit->t = t;
        const Eigen::Vector2d n = (o + t * d) / r;
        hit->normal = Eigen::Vector3d(n.x(), n.y(), 0.0);
        found = true;
      }
    }
  }
  if (std::abs(dir.z()) > 1e-12) {
    const double t = (shape.center.z() + h - origin.z()) / dir.z();
    if (t > kMinT && t < hit->t && (o + t * d).squaredNorm() <= r * r) {
      hit->t = t;
      hit->normal = Eigen::Vector3d::UnitZ();
      found = true;
    }
  }
  return found;
}

Eigen::Vector3f ShapeAlbedo(const Shape& shape, const Eigen::Vector3d& p,
                            double footprint) {
  const double fp = std::max(footprint, 1e-4);
  double n = 0.0;
  float contrast = 0.5f;
  switch (shape.surface) {
    case SurfaceKind::kFoliage:
      // Leaves: strong detail at centimetre scale.
      n = FilteredFbm3(shape.seed, p.x(), p.y(), p.z(), 0.25, 6, fp);
      contrast = 1.4f;
      break;
    case SurfaceKind::kBark:
      // Vertical furrows: stretched noise.
      n = FilteredFbm3(shape.seed, p.x() * 3.0, p.y() * 3.0, p.z() * 0.4, 0.2,
                       5, fp);
      contrast = 1.0f;
      break;
    case SurfaceKind::kWood:
      n = FilteredFbm3(shape.seed, p.x() * 4.0, p.y() * 4.0, p.z() * 0.5, 0.1,
                       5, fp);
      contrast = 0.8f;
      break;
  }
  const float m =
      std::clamp(1.0f + contrast * static_cast<float>(n), 0.1f, 2.2f);
  return shape.color * m;
}

}  // namespace dcslam
