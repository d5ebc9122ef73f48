// The sweep interpolation between overlapping sections (recon/src/points/sweep_interpolation.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "frame_stages.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "points/point_set.h"
#include "points/sweep_interpolation.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;

namespace {
Polygon2 circle(double r, Vector2d c = {0, 0}) {
  Polygon2 p;
  const int n = static_cast<int>(std::ceil(2 * std::numbers::pi * r / 0.5));
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    p.push_back(c + r * Vector2d(std::cos(a), std::sin(a)));
  }
  return p;
}

// An axis-aligned rectangle [x0, x1] x [y0, y1], CCW, points 0.5 mm apart.
Polygon2 rectangle(double x0, double x1, double y0, double y1) {
  const Polygon2 corners{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return resample_spacing(corners, 0.5);
}

double total_area(const std::vector<Polygon2>& polys) {
  double a = 0;
  for (const auto& p : polys) a += signed_area(p);
  return a;
}
}  // namespace

TEST(SweepInterpolation, ConcentricCirclesGiveTheLinearRadius) {
  // Between radius 20 and radius 10 the fraction-t section is the circle of
  // radius 20 - 10 t. Tolerance 0.15 mm: the 0.5 mm grid's iso-line follows
  // a field that is linear across each cell along the radius, and a sweep
  // path ends on X's boundary within a cell's diagonal share of it.
  const auto out = sweep_interpolate({circle(20)}, {circle(10)}, {0.25, 0.5, 0.75});
  ASSERT_EQ(out.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(out[static_cast<std::size_t>(k)].size(), 1u);
    const double r = 20 - 10 * 0.25 * (k + 1);
    for (const auto& q : out[static_cast<std::size_t>(k)][0])
      EXPECT_NEAR(q.norm(), r, 0.15) << "t = " << 0.25 * (k + 1);
  }
}

TEST(SweepInterpolation, ACutMovesAlongABandWhileItsWallsStay) {
  // A band 10 mm wide, cut at x = 40 on one section and at x = 10 on the
  // next: the fraction-t section is the band cut at x = 40 - 30 t, walls
  // unchanged. Blended signed distances leave the cut within 5 mm (half the
  // width) of x = 10 for every t; here it must move at constant speed.
  const auto a = rectangle(0, 40, 0, 10), b = rectangle(0, 10, 0, 10);
  const auto out = sweep_interpolate({a}, {b}, {0.25, 0.5, 0.75});
  ASSERT_EQ(out.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const double t = 0.25 * (k + 1), cut = 40 - 30 * t;
    const auto& polys = out[static_cast<std::size_t>(k)];
    ASSERT_EQ(polys.size(), 1u);
    double xmax = -1e9, ymin = 1e9, ymax = -1e9;
    for (const auto& q : polys[0]) {
      xmax = std::max(xmax, q.x());
      ymin = std::min(ymin, q.y());
      ymax = std::max(ymax, q.y());
    }
    // 0.3 mm: the cut is the level d = (1 - t) L of a field sampled every
    // 0.5 mm, and the band's corners round off by up to a cell.
    EXPECT_NEAR(xmax, cut, 0.3) << "t = " << t;
    EXPECT_NEAR(ymin, 0, 0.1) << "t = " << t;
    EXPECT_NEAR(ymax, 10, 0.1) << "t = " << t;
    EXPECT_NEAR(total_area(polys), 10 * cut, 0.03 * 10 * cut) << "t = " << t;
  }
  // Symmetric in time: from b to a the same sections come in reverse.
  const auto back = sweep_interpolate({b}, {a}, {0.25});
  ASSERT_EQ(back.size(), 1u);
  EXPECT_NEAR(total_area(back[0]), 10 * (10 + 30 * 0.25), 0.03 * 175);
}

TEST(SweepInterpolation, SectionsThatDoNotOverlapOrBadFractions) {
  EXPECT_TRUE(sweep_interpolate({circle(5)}, {circle(5, {20, 0})}, {0.5}).empty());
  EXPECT_TRUE(sweep_interpolate({}, {circle(5)}, {0.5}).empty());
  EXPECT_THROW(sweep_interpolate({circle(5)}, {circle(4)}, {0.0}), InvalidInputError);
  EXPECT_THROW(sweep_interpolate({circle(5)}, {circle(4)}, {1.0}), InvalidInputError);
  EXPECT_THROW(sweep_interpolate({circle(5)}, {circle(4)}, {std::nan("")}), InvalidInputError);
  EXPECT_THROW(sweep_interpolate({circle(5)}, {circle(4)}, {0.5}, {.grid_mm = 0}),
               InvalidInputError);
  EXPECT_THROW(sweep_interpolate({circle(5)}, {Polygon2{{0, 0}, {1, 0}}}, {0.5}),
               InvalidInputError);
  // The reconstruction's switch: read from JSON, negative or NaN refused.
  EXPECT_EQ(recon_params_from_json({{"points", {{"sweep_slope", 2}}}}, "p").points.sweep_slope,
            2.0);
  EXPECT_THROW(recon_params_from_json({{"points", {{"sweep_slope", -1}}}}, "p"), InvalidInputError);
  const auto series = test_support::exact_series("ellipsoid");
  ReconParams bad;
  bad.points.sweep_slope = std::nan("");
  EXPECT_THROW(frame_point_sets(series.contours, 0, bad), InvalidInputError);
}

TEST(SweepInterpolation, TiltedValvePlaneOfTheCrescent) {
  // The crescent phantom with its default 15 deg valve plane (8 mm slices,
  // exact contours): the plane's trace moves about 30 mm across per gap, so
  // correspondence paths cut the septal arc. Measured worst distance of an
  // interpolated point to the true surface, without the cut-plane rule
  // (points.cut_planes off): 3.51 mm along the correspondence, 2.58 mm with
  // the sweep (sweep_slope 2) in the three basal gaps; points beyond 1 mm
  // 1.51 % -> 0.53 %. The sweep moves the cut at constant speed, so a horn
  // the plane leaves early in a gap stays too long. With the plane found
  // from the basal chords (the default) the three gaps are interpolated
  // across it instead: 0.79 mm, none beyond 1 mm, and the sweep is not
  // reached. The limits are those figures plus 0.1 mm / 0.1 points.
  const auto series = test_support::exact_series("crescent-rv");
  const auto shape = series.truth.frame_shape(0);
  auto measure = [&](double slope, bool cut_planes, int& swept) {
    ReconParams p;
    p.points.sweep_slope = slope;
    p.points.cut_planes.enabled = cut_planes;
    const auto sets = frame_point_sets(series.contours, 0, p);
    swept = 0;
    for (const auto& g : sets.at(0).gaps) swept += g.sweep_interpolated;
    double worst = 0;
    int n = 0, over = 0;
    for (std::size_t i = 0; i < sets[0].points.size(); ++i) {
      if (sets[0].kinds[i] != PointKind::Interpolated) continue;
      const double d = std::abs(shape->closest_surface_point(sets[0].points[i]).signed_distance_mm);
      worst = std::max(worst, d);
      ++n;
      over += d > 1;
    }
    return std::pair{worst, 100.0 * over / n};
  };
  int swept_off = 0, swept_on = 0, swept_planes = 0;
  const auto [worst_off, share_off] = measure(0, false, swept_off);
  const ReconParams defaults;
  EXPECT_EQ(defaults.points.sweep_slope, 0.0);  // off unless asked for
  const auto [worst_on, share_on] = measure(2.0, false, swept_on);
  const auto [worst_planes, share_planes] = measure(2.0, true, swept_planes);
  EXPECT_EQ(swept_off, 0);
  EXPECT_EQ(swept_on, 3);
  EXPECT_EQ(swept_planes, 0);
  EXPECT_GT(worst_off, 3.4);
  EXPECT_LT(worst_on, 2.7);
  EXPECT_LT(worst_planes, 0.9);
  EXPECT_GT(share_off, 1.4);
  EXPECT_LT(share_on, 0.63);
  EXPECT_EQ(share_planes, 0.0);
}
