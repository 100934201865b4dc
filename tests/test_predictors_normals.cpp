// Unit tests of the four predictors and the normal propagation (equations 1, 2).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "normals.h"
#include "predictors.h"

using namespace ptz;

static double length(const Vec3d& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

TEST_CASE("predictors: on a grid in the xy plane they name the four neighbours", "[predictors]") {
  const Vec3i d{3, 0, 0};
  const Vec3d n{0, 0, 1};
  Predictions p = predict(d, n);
  CHECK(p.p[kBase] == Vec3i{0, 0, 0});
  CHECK(p.p[kForward] == Vec3i{3, 0, 0});
  CHECK(p.p[kLeft] == Vec3i{0, 3, 0});  // n x d turns d a quarter turn counter-clockwise
  CHECK(p.p[kRight] == Vec3i{0, -3, 0});
  for (Predictor k : {kBase, kLeft, kRight, kForward}) CHECK(predict_one(k, d, n) == p.p[k]);
}

TEST_CASE("predictors: rounding to the grid is half-up and mode independent", "[predictors]") {
  CHECK(round_to_grid(0.5) == 1);
  CHECK(round_to_grid(-0.5) == 0);
  CHECK(round_to_grid(1.49999) == 1);
  CHECK(round_to_grid(-2.5) == -2);
}

TEST_CASE("normals: a turn of at least 30 degrees uses the cross product (eq. 1), oriented like the parent",
          "[normals]") {
  Vec3d n = propagate_normal({0, 0, 1}, {1, 0, 0}, {0, 1, 0});
  CHECK(n.z == Approx(1.0));
  Vec3d flipped = propagate_normal({0, 0, -1}, {1, 0, 0}, {0, 1, 0});
  CHECK(flipped.z == Approx(-1.0));
  Vec3d turn30 = propagate_normal({0, 0, 1}, {10, 0, 0}, {10, 6, 0});  // about 31 degrees
  CHECK(turn30.z == Approx(1.0));
}

TEST_CASE("normals: a small turn projects the parent normal off the new edge (eq. 2)", "[normals]") {
  const Vec3d parent{0, 0.6, 0.8};
  const Vec3i d{10, 1, 0};
  Vec3d n = propagate_normal(parent, {1, 0, 0}, d);
  CHECK(length(n) == Approx(1.0));
  CHECK(n.x * d.x + n.y * d.y + n.z * d.z == Approx(0.0).margin(1e-12));
  CHECK(n.z > 0.7);  // stays close to the parent's
}

TEST_CASE("normals: degenerate edges keep a usable unit normal", "[normals]") {
  const Vec3d parent{0, 0, 1};
  Vec3d same = propagate_normal(parent, {1, 0, 0}, {0, 0, 0});  // zero edge: nothing learnt
  CHECK(same.z == 1.0);
  Vec3d along = propagate_normal(parent, {0, 0, 0}, {0, 0, 5});  // normal parallel to the edge
  CHECK(length(along) == Approx(1.0));
  CHECK(along.z == Approx(0.0).margin(1e-12));
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> c(-50, 50);
  Vec3d n = kRootNormal;
  Vec3i prev{};
  for (int i = 0; i < 10000; ++i) {
    Vec3i d{c(rng), c(rng), c(rng)};
    n = propagate_normal(n, prev, d);
    REQUIRE(std::isfinite(n.x));
    REQUIRE(length(n) == Approx(1.0));
    prev = d;
  }
}
