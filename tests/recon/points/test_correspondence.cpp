// Point correspondence between neighbouring contours (recon/src/points/correspondence.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "frame_stages.h"
#include "phantoms/phantom.h"
#include "points/correspondence.h"
#include "points/point_set.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/json_fields.h"
#include "rvbench/polygon.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;

namespace {
// A circle of radius r (CCW, about 1 mm spacing) cut by the line y = cut,
// keeping y <= cut: a basal section under a valve plane.
Polygon2 cut_circle(double r, double cut) {
  // The arc runs counter-clockwise from the cut's left end (angle pi - t0)
  // under the circle to its right end (2 pi + t0); the cut closes it.
  const double t0 = std::asin(cut / r), sweep = std::numbers::pi + 2 * t0;
  const int arc_n = static_cast<int>(std::ceil(r * sweep));
  Polygon2 p;
  for (int i = 0; i < arc_n; ++i) {
    const double t = std::numbers::pi - t0 + sweep * i / arc_n;
    p.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  const double half = std::sqrt(r * r - cut * cut);
  const int cut_n = static_cast<int>(std::ceil(2 * half));
  for (int i = 0; i < cut_n; ++i) p.emplace_back(half - 2 * half * i / cut_n, cut);
  return p;
}

Polygon2 ellipse(double a, double b, int n, int start) {
  Polygon2 p;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * (i + start) / n;
    p.emplace_back(a * std::cos(t), b * std::sin(t));
  }
  return p;
}
}  // namespace

TEST(Correspondence, AMovingValveCutPairsWithTheOtherCut) {
  // Two sections 8 mm apart under a valve plane that moves 6 mm across them
  // (y = 4 and y = 10 on a circle of radius 20). The cut is 39 mm of a's 110
  // mm perimeter and 35 mm of b's 118 mm: equal arc fractions pair the ends
  // of a's cut with b's free wall. Paired by matched normals or least area,
  // every point of a's cut more than 2 mm from its ends lies on b's cut
  // (within 1e-9 mm: b's cut is a straight polygon edge chain). The least
  // area band does not: it saves area by joining part of a's cut to b's
  // wall, 4 mm below b's cut (measured 4.03), the reason it came out 1.3 %
  // low on the crescent phantom.
  const Polygon2 a = cut_circle(20, 4), b = cut_circle(20, 10);
  const double half_a = std::sqrt(400.0 - 16.0);
  auto worst_off_cut = [&](CorrespondenceMethod method) {
    CorrespondenceParams params;
    params.method = method;
    const auto c = correspond_contours(a, b, 8.0, params);
    const ArcLengthCurve ca(a), cb(b);
    double worst = 0;
    for (int q = 0; q < 2000; ++q) {
      const double f = q / 2000.0;
      const Vector2d p = ca.at(f);
      if (std::abs(p.y() - 4) > 1e-9 || std::abs(p.x()) > half_a - 2) continue;
      worst = std::max(worst, std::abs(cb.at(c.b_of_a(f)).y() - 10));
    }
    return worst;
  };
  EXPECT_LT(worst_off_cut(CorrespondenceMethod::MatchedNormals), 1e-9);
  std::printf("off the cut: least area %.2f mm, arc length %.2f mm\n",
              worst_off_cut(CorrespondenceMethod::MinimalArea),
              worst_off_cut(CorrespondenceMethod::ArcLength));
  EXPECT_GT(worst_off_cut(CorrespondenceMethod::MinimalArea), 1.0);
  EXPECT_GT(worst_off_cut(CorrespondenceMethod::ArcLength), 1.0);
}

TEST(Correspondence, IdenticalContoursPairEachPointWithItself) {
  // The same ellipse, its vertex list starting 17 vertices later. Matched
  // normals: the path is the diagonal (every pair costs 0), whatever the
  // start, so each point pairs with itself (within 1e-9 mm). Least area
  // has no diagonal step: its path is a staircase, and the midpoints of its
  // steps pair points up to half an edge apart (edges here are 0.8 mm at most).
  const Polygon2 a = ellipse(30, 15, 180, 0), b = ellipse(30, 15, 180, 17);
  for (auto [method, tolerance] :
       {std::pair{CorrespondenceMethod::MatchedNormals, 1e-9},
        std::pair{CorrespondenceMethod::MinimalArea, 0.5 * 2 * std::numbers::pi * 30 / 180}}) {
    CorrespondenceParams params;
    params.method = method;
    const auto c = correspond_contours(a, b, 8.0, params);
    const ArcLengthCurve ca(a), cb(b);
    double worst = 0;
    for (int q = 0; q < 500; ++q)
      worst = std::max(worst, (ca.at(q / 500.0) - cb.at(c.b_of_a(q / 500.0))).norm());
    EXPECT_LT(worst, tolerance) << static_cast<int>(method);
  }
}

TEST(Correspondence, LookupsAreMonotonePeriodicAndFinite) {
  // A crescent section and the next one of the crescent phantom.
  const auto shape = phantoms::make_crescent_rv({});
  auto section = [&](double z) {
    const auto loops = shape->section(
        phantoms::Plane::from_normal(Eigen::Vector3d(0, 0, z), Eigen::Vector3d::UnitZ()), 1.0);
    Polygon2 p;
    for (const auto& q : loops.at(0).points) p.emplace_back(q.x(), q.y());
    return p;
  };
  const Polygon2 a = section(-20), b = section(-28);
  const auto c = correspond_contours(a, b, 8.0);
  ASSERT_GE(c.fa.size(), a.size());
  EXPECT_DOUBLE_EQ(c.fa.back(), c.fa.front() + 1);
  EXPECT_DOUBLE_EQ(c.fb.back(), c.fb.front() + 1);
  double last = c.b_of_a(-1.0);
  for (int q = 1; q <= 3000; ++q) {
    const double f = -1.0 + q / 1000.0;
    const double g = c.b_of_a(f);
    ASSERT_TRUE(std::isfinite(g)) << f;
    EXPECT_GE(g, last - 1e-12) << f;
    EXPECT_NEAR(c.b_of_a(f + 1), g + 1, 1e-9);
    EXPECT_TRUE(std::isfinite(c.a_of_b(f)));
    last = g;
  }
  // The ends of a turn, where rounding once returned -inf.
  for (double f : {c.fa.front(), c.fa.back(), std::nextafter(c.fa.back(), 0.0),
                   std::nextafter(c.fa.front(), -1.0), c.fb.back() + 1e3, c.fb.front() - 1e3}) {
    EXPECT_TRUE(std::isfinite(c.b_of_a(f))) << f;
    EXPECT_TRUE(std::isfinite(c.a_of_b(f))) << f;
  }
}

TEST(Correspondence, OutflowPhantomsGiveFinitePointSets) {
  // These stacks gave non-finite interpolated points (and TetGen then never
  // returned) before the lookup guarded the ends of a turn.
  for (double thickness : {6.0, 10.0})
    for (const char* method : {"matched-normals", "minimal-area", "arc-length"}) {
      phantoms::PhantomSpec spec;
      spec.family = "rv-outflow";
      spec.motion.frames = 10;
      spec.acquisition.slice_thickness_mm = thickness;
      const auto series =
          phantoms::generate_series(spec, phantoms::Subject{"phantom", 'F', 30, 1.6, 900, 150, 60});
      ReconParams p;
      p.points.correspondence = enum_from_string<CorrespondenceMethod>(method, "correspondence");
      for (const auto& ps : frame_point_sets(series.contours, 0, p))
        for (const auto& q : ps.points)
          ASSERT_TRUE(q.allFinite()) << thickness << " mm, " << method;
    }
}

TEST(Correspondence, PruningGivesTheFullSearchsPathToTheBit) {
  // The pruned search leaves out nodes costlier than a known path; the path
  // it returns must be the full search's, fraction for fraction, ties
  // included. Pairs: noisy crescents (the cohort's contours: radial noise,
  // shifted and scaled between layers, other vertex counts and starts), a
  // cut circle beside a full one (the valve cut), identical contours (every
  // diagonal step ties with a detour of equal cost at zero distance) and
  // contours with repeated vertices (zero-length edges, normals of
  // coincident points, where 1 - cos can round below zero).
  std::mt19937 rng(20261221);
  std::uniform_real_distribution<double> u(0, 1);
  auto crescent = [&](double r, double depth, int n, double noise, Vector2d shift) {
    Polygon2 p;
    const int start = static_cast<int>(u(rng) * n);
    for (int k = 0; k < n; ++k) {
      const int i = (k + start) % n;
      const double t = 2 * std::numbers::pi * i / n;
      // A disc with a bite out of one side: the septum's bulge.
      const double bite = depth * std::max(0.0, std::cos(t));
      const double rr = r * (1 - bite) + noise * (2 * u(rng) - 1);
      p.push_back(shift + Vector2d(rr * std::cos(t), 0.8 * rr * std::sin(t)));
    }
    return p;
  };
  std::vector<std::pair<Polygon2, Polygon2>> pairs;
  for (int k = 0; k < 12; ++k) {
    const double r = 15 + 20 * u(rng);
    const Polygon2 a = crescent(r, 0.7 * u(rng), 60 + static_cast<int>(90 * u(rng)), 0.8, {0, 0});
    const Polygon2 b =
        crescent(r * (0.8 + 0.3 * u(rng)), 0.7 * u(rng), 60 + static_cast<int>(90 * u(rng)), 0.8,
                 {4 * u(rng) - 2, 4 * u(rng) - 2});
    pairs.emplace_back(a, b);
  }
  pairs.emplace_back(cut_circle(20, 8), ellipse(20, 20, 126, 0));
  pairs.emplace_back(ellipse(25, 15, 80, 0), ellipse(25, 15, 80, 0));
  Polygon2 repeated = ellipse(18, 12, 50, 3);
  for (std::size_t i = 0; i < repeated.size(); i += 7)
    repeated.insert(repeated.begin() + static_cast<long>(i), repeated[i]);
  pairs.emplace_back(repeated, repeated);
  pairs.emplace_back(repeated, ellipse(18, 12, 61, 0));
  int compared = 0;
  for (const auto& [a, b] : pairs)
    for (auto method : {CorrespondenceMethod::MatchedNormals, CorrespondenceMethod::MinimalArea})
      for (double gap : {1.6, 8.0}) {
        CorrespondenceParams full;
        full.method = method;
        full.pruned = false;
        CorrespondenceParams pruned = full;
        pruned.pruned = true;
        const auto x = correspond_contours(a, b, gap, full);
        const auto y = correspond_contours(a, b, gap, pruned);
        ASSERT_EQ(x.fa, y.fa) << "pair " << compared / 4;
        ASSERT_EQ(x.fb, y.fb) << "pair " << compared / 4;
        ++compared;
      }
  EXPECT_EQ(compared, 4 * static_cast<int>(pairs.size()));
}

TEST(Correspondence, BadInputIsRejected) {
  const Polygon2 tri{{0, 0}, {1, 0}, {0, 1}}, two{{0, 0}, {1, 0}};
  EXPECT_THROW(correspond_contours(two, tri, 8.0), InvalidInputError);
  EXPECT_THROW(correspond_contours(tri, two, 8.0), InvalidInputError);
  EXPECT_THROW(correspond_contours(tri, tri, 0.0), InvalidInputError);
  EXPECT_THROW(correspond_contours(tri, tri, std::nan("")), InvalidInputError);
  const Polygon2 point{{1, 1}, {1, 1}, {1, 1}}, with_nan{{0, 0}, {std::nan(""), 0}, {0, 1}};
  EXPECT_THROW(correspond_contours(point, tri, 8.0), InvalidInputError);
  EXPECT_THROW(correspond_contours(tri, with_nan, 8.0), InvalidInputError);
  CorrespondenceParams bad;
  bad.normal_weight = -1;
  EXPECT_THROW(correspond_contours(tri, tri, 8.0, bad), InvalidInputError);
  bad = {};
  bad.normal_smoothing_mm = 0;
  EXPECT_THROW(correspond_contours(tri, tri, 8.0, bad), InvalidInputError);
  // Through the parameters: an unknown method, a negative weight.
  nlohmann::json j = {{"points", {{"correspondence", "nearest"}}}};
  EXPECT_THROW(recon_params_from_json(j, "params"), InvalidInputError);
  j = {{"points", {{"normal_weight", -1}}}};
  EXPECT_THROW(recon_params_from_json(j, "params"), InvalidInputError);
  j = {{"points", {{"correspondence", "minimal-area"}, {"normal_weight", 3}}}};
  const auto p = recon_params_from_json(j, "params");
  EXPECT_EQ(p.points.correspondence, CorrespondenceMethod::MinimalArea);
  EXPECT_EQ(p.points.normal_weight, 3);
  EXPECT_EQ(to_json(p)["points"]["correspondence"], "minimal-area");
}

TEST(Polygon, SelfIntersectionSweepFindsTheFirstPairOfAScanOfAllPairs) {
  // find_self_intersection sweeps over x; it must report exactly what a
  // scan of all pairs (i < j, in order) reports first, on simple and on
  // crossing polygons: random star-shaped polygons with noise (most of
  // them cross), the cut circles above (simple), and an axis-aligned
  // figure eight whose edges share x ranges.
  auto brute = [](const Polygon2& p) {
    const int n = static_cast<int>(p.size());
    for (int i = 0; i < n; ++i)
      for (int j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;
        const Vector2d a = p[i], b = p[(i + 1) % n], c = p[j], d = p[(j + 1) % n];
        auto orient = [](const Vector2d& u, const Vector2d& v, const Vector2d& w) {
          return (v.x() - u.x()) * (w.y() - u.y()) - (v.y() - u.y()) * (w.x() - u.x());
        };
        const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
                     o4 = orient(c, d, b);
        if ((o1 > 0) != (o2 > 0) && (o3 > 0) != (o4 > 0) && o1 != 0 && o2 != 0 && o3 != 0 &&
            o4 != 0)
          return std::pair{i, j};
      }
    return std::pair{-1, -1};
  };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  int crossing = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 3 + trial % 60;
    const double jitter = (trial % 4) * 0.6;
    Polygon2 p;
    for (int i = 0; i < n; ++i) {
      const double t = 2 * std::numbers::pi * i / n, r = 10 + jitter * 5 * noise(rng);
      p.emplace_back(r * std::cos(t) + jitter * noise(rng), r * std::sin(t) + jitter * noise(rng));
    }
    const auto expected = brute(p);
    crossing += expected.first >= 0;
    EXPECT_EQ(find_self_intersection(p), expected) << "trial " << trial;
  }
  EXPECT_GT(crossing, 50);
  EXPECT_LT(crossing, 250);
  EXPECT_EQ(find_self_intersection(cut_circle(20, 4)), std::pair(-1, -1));
  const Polygon2 eight{{0, 0}, {2, 2}, {2, 0}, {0, 2}};
  EXPECT_EQ(find_self_intersection(eight), brute(eight));
  EXPECT_EQ(find_self_intersection(eight), std::pair(0, 2));
  Polygon2 with_nan = eight;
  with_nan[1].x() = std::nan("");
  EXPECT_EQ(find_self_intersection(with_nan), brute(with_nan));
}
