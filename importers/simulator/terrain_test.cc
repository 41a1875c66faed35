#include "importers/simulator/terrain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "colmap_ext/util/check.h"
#include "importers/simulator/objects.h"

namespace dcslam {
namespace {

TerrainOptions SmallTerrain() {
  TerrainOptions o;
  o.relief_m = 0.08;
  o.bump_m = 0.04;
  o.bump_wavelength_m = 0.5;
  o.near_extent_m = 8.0;
  o.far_extent_m = 60.0;
  return o;
}

// Reference intersection: tiny fixed steps, then bisection.
double BruteForceIntersect(const Terrain& terrain, const Eigen::Vector3d& o,
                           const Eigen::Vector3d& d, double t_max) {
  double prev = 0.0;
  for (double t = 0.0; t <= t_max; t += 1e-3) {
    const Eigen::Vector3d p = o + t * d;
    if (p.z() - terrain.Height(p.x(), p.y()) < 0.0) {
      double a = prev, b = t;
      for (int i = 0; i < 40; ++i) {
        const double m = 0.5 * (a + b);
        const Eigen::Vector3d q = o + m * d;
        (q.z() - terrain.Height(q.x(), q.y()) < 0.0 ? b : a) = m;
      }
      return a;
    }
    prev = t;
  }
  return -1.0;
}

TEST(Terrain, IntersectionMatchesBruteForce) {
  const Terrain terrain(SmallTerrain(), 7, {});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d o(2 * u(rng), 2 * u(rng), 1.0 + 0.3 * u(rng));
    // From straight down to 10 degrees below the horizon.
    const double el = -(10.0 + 40.0 * (u(rng) + 1.0)) * M_PI / 180.0;
    const double az = M_PI * u(rng);
    const Eigen::Vector3d d(std::cos(el) * std::cos(az),
                            std::cos(el) * std::sin(az), std::sin(el));
    double t = 0.0;
    const bool hit = terrain.Intersect(o, d, 15.0, &t, 1e-5);
    const double ref = BruteForceIntersect(terrain, o, d, 15.0);
    ASSERT_EQ(hit, ref >= 0.0) << i;
    if (!hit) continue;
    ++hits;
    EXPECT_NEAR(t, ref, 2e-3 + 1e-4 * t) << i;
    const Eigen::Vector3d p = o + t * d;
    EXPECT_GE(p.z() - terrain.Height(p.x(), p.y()), -1e-6);
  }
  EXPECT_GT(hits, 150);
}

TEST(Terrain, SlopeBoundHoldsAndNormalsAreUnit) {
  const Terrain terrain(SmallTerrain(), 11, {});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.5, 3.5);
  double max_seen = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const double x = u(rng), y = u(rng), h = 1e-3;
    const double gx =
        (terrain.Height(x + h, y) - terrain.Height(x - h, y)) / (2 * h);
    const double gy =
        (terrain.Height(x, y + h) - terrain.Height(x, y - h)) / (2 * h);
    max_seen = std::max(max_seen, std::hypot(gx, gy));
    EXPECT_NEAR(terrain.Normal(x, y).norm(), 1.0, 1e-9);
  }
  EXPECT_LE(max_seen, terrain.max_slope());
  EXPECT_GT(max_seen, 0.05);  // There is relief.
  EXPECT_LT(terrain.max_height() - terrain.min_height(), 2.5);
}

TEST(Terrain, FlatSpotsAreFlatAndDeterministic) {
  const FlatSpot spot{Eigen::Vector2d(0.7, -0.4), 0.12, 0.05};
  const Terrain a(SmallTerrain(), 21, {spot});
  const Terrain b(SmallTerrain(), 21, {spot});
  const double h0 = a.Height(0.7, -0.4);
  for (double dx = -0.08; dx <= 0.08; dx += 0.01) {
    for (double dy = -0.08; dy <= 0.08; dy += 0.01) {
      EXPECT_NEAR(a.Height(0.7 + dx, -0.4 + dy), h0, 1e-6);
      // Gradients are central differences over one grid cell (2 cm).
      if (std::hypot(dx, dy) < spot.radius_m - 0.04) {
        EXPECT_NEAR(a.Normal(0.7 + dx, -0.4 + dy).z(), 1.0, 1e-6);
      }
    }
  }
  EXPECT_EQ(a.Height(1.3, 2.1), b.Height(1.3, 2.1));
  const Terrain c(SmallTerrain(), 22, {spot});
  EXPECT_NE(a.Height(1.3, 2.1), c.Height(1.3, 2.1));
}

TEST(Terrain, RejectsBadOptions) {
  TerrainOptions o = SmallTerrain();
  o.near_spacing_m = 0.0;
  EXPECT_THROW(o.Check(), Error);
  o = SmallTerrain();
  o.far_extent_m = 4.0;
  EXPECT_THROW(o.Check(), Error);
}

TEST(Objects, IntersectionsAreExact) {
  Shape ball;
  ball.kind = ShapeKind::kEllipsoid;
  ball.center = Eigen::Vector3d(5, 0, 1);
  ball.radii = Eigen::Vector3d(1, 2, 0.5);
  ShapeHit hit;
  hit.t = 1e9;
  ASSERT_TRUE(IntersectShape(ball, Eigen::Vector3d(0, 0, 1),
                             Eigen::Vector3d::UnitX(), &hit));
  EXPECT_NEAR(hit.t, 4.0, 1e-12);
  EXPECT_NEAR(hit.normal.x(), -1.0, 1e-12);
  Shape post;
  post.kind = ShapeKind::kCylinder;
  post.center = Eigen::Vector3d(0, 3, 0);
  post.radii = Eigen::Vector3d(0.1, 0.1, 1.2);
  hit.t = 1e9;
  ASSERT_TRUE(IntersectShape(post, Eigen::Vector3d(0, 0, 0.5),
                             Eigen::Vector3d::UnitY(), &hit));
  EXPECT_NEAR(hit.t, 2.9, 1e-12);
  // Above the post: misses the side, hits the top cap from above.
  hit.t = 1e9;
  ASSERT_TRUE(IntersectShape(post, Eigen::Vector3d(0, 3, 2),
                             -Eigen::Vector3d::UnitZ(), &hit));
  EXPECT_NEAR(hit.t, 0.8, 1e-12);
  hit.t = 1e9;
  EXPECT_FALSE(IntersectShape(post, Eigen::Vector3d(0, 0, 1.5),
                              Eigen::Vector3d::UnitY(), &hit));
}

TEST(Objects, PlacedOutsideThePatchOnTheGround) {
  const Terrain terrain(SmallTerrain(), 2, {});
  ObjectOptions o;
  o.max_distance_m = 25.0;
  const auto shapes = PlaceObjects(o, 9, 1.0, 0.8, terrain);
  EXPECT_EQ(shapes.size(),
            static_cast<size_t>(2 * o.num_trees + o.num_bushes + o.num_posts));
  for (const Shape& s : shapes) {
    const bool outside = std::abs(s.center.x()) > 1.0 + o.clearance_m ||
                         std::abs(s.center.y()) > 0.8 + o.clearance_m;
    EXPECT_TRUE(outside) << s.center.transpose();
    EXPECT_GT(s.bound_radius, 0.0);
  }
  EXPECT_THROW(PlaceObjects(ObjectOptions{-1}, 9, 1, 1, terrain), Error);
}

}  // namespace
}  // namespace dcslam
