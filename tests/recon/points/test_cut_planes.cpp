// Planar cuts across a contour stack (recon/src/points/cut_planes.h): detection from
// the chords of measured contours, and interpolation across them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "frame_stages.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "points/cut_planes.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"
#include "rvbench/polygon.h"
#include "test_paths.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
constexpr double kPi = std::numbers::pi;

// The part of the disc of radius r where m . w <= c, CCW, boundary points
// about 0.5 mm apart: an exact section of a vertical cylinder cut by a plane.
Polygon2 cut_disc(double r, const HalfPlane2& h) {
  Polygon2 disc;
  const int n = static_cast<int>(std::ceil(2 * kPi * r / 0.5));
  for (int i = 0; i < n; ++i)
    disc.push_back(r * Vector2d(std::cos(2 * kPi * i / n), std::sin(2 * kPi * i / n)));
  if (h.c >= r) return disc;  // the line misses the disc
  if (h.c <= -r) return {};
  // Arc from one end of the chord to the other through the inside, then the chord.
  const Vector2d foot = h.c * h.m, along(-h.m.y(), h.m.x());
  const double half = std::sqrt(r * r - h.c * h.c);
  const Vector2d p = foot - half * along,
                 q = foot + half * along;  // CCW: arc from q to p, chord p -> q
  const double a0 = std::atan2(q.y(), q.x());
  double a1 = std::atan2(p.y(), p.x());
  while (a1 <= a0) a1 += 2 * kPi;
  Polygon2 out;
  const int na = std::max(8, static_cast<int>(std::ceil((a1 - a0) * r / 0.5)));
  for (int i = 0; i <= na; ++i) {
    const double a = a0 + (a1 - a0) * i / na;
    out.push_back(r * Vector2d(std::cos(a), std::sin(a)));
  }
  const int nc = std::max(2, static_cast<int>(std::ceil(2 * half / 0.5)));
  for (int i = 1; i < nc; ++i) out.push_back(p + (q - p) * (static_cast<double>(i) / nc));
  return out;
}

// A vertical cylinder (radius r, axis z) cut by the plane of unit normal
// (0, -sin t, cos t) through (0, 0, z0), the shape below it, sliced at
// z = 0, gap, 2 gap, ... up to the plane: a stack with exact chords.
ContourStack cut_cylinder(double r, double tilt_deg, double z0, double gap, int layers,
                          CutPlane* truth = nullptr) {
  ContourStack st;
  st.group = "test";
  const double t = tilt_deg * kPi / 180;
  CutPlane plane;
  plane.normal = Vector3d(0, -std::sin(t), std::cos(t));
  plane.offset = plane.normal.dot(Vector3d(0, 0, z0));
  for (int k = 0; k < layers; ++k) {
    StackLayer l;
    l.position_mm = k * gap;
    const Polygon2 p = cut_disc(r, half_plane_on_layer(plane, st, l.position_mm));
    l.measured = {p};
    l.contours = {resample_spacing(p, 1.5)};
    st.layers.push_back(l);
  }
  if (truth) *truth = plane;
  return st;
}

double area_of(const std::vector<Polygon2>& polys) {
  double a = 0;
  for (const auto& p : polys) a += signed_area(p);
  return a;
}
}  // namespace

TEST(CutPlanes, StraightRunsAreChordsTheShapeLiesBehind) {
  // A disc of radius 20 cut at 10 mm from its centre: one chord, 34.6 mm.
  const Polygon2 p = cut_disc(20, {{0, 1}, 10});
  const auto runs = straight_runs(p, 0.05, 10);
  ASSERT_EQ(runs.size(), 1u);
  const Vector2d a = p[static_cast<std::size_t>(runs[0].first)],
                 b = p[static_cast<std::size_t>(runs[0].second)];
  EXPECT_NEAR((b - a).norm(), 2 * std::sqrt(300.0), 0.01);
  EXPECT_NEAR(a.y(), 10, 1e-9);
  EXPECT_NEAR(b.y(), 10, 1e-9);
  // The arc itself has no run: 10 mm of a 20 mm circle bows 0.63 mm.
  EXPECT_TRUE(straight_runs(cut_disc(20, {{0, 1}, 30}), 0.05, 10).empty());
  // Too short at 40 mm minimum; a straight side the shape lies on both
  // sides of (a notch's floor) is not a chord.
  EXPECT_TRUE(straight_runs(p, 0.05, 40).empty());
  Polygon2 notched;
  for (const auto& q : resample_spacing(
           Polygon2{{0, 0}, {40, 0}, {40, 30}, {25, 30}, {25, 10}, {15, 10}, {15, 30}, {0, 30}},
           0.5))
    notched.push_back(q);
  const auto notch_runs = straight_runs(notched, 0.05, 9);
  for (const auto& [i, j] : notch_runs) {
    const Vector2d u = notched[static_cast<std::size_t>(i)],
                   v = notched[static_cast<std::size_t>(j)];
    EXPECT_FALSE(std::abs(u.y() - 10) < 1e-9 && std::abs(v.y() - 10) < 1e-9)
        << "the notch floor is not a chord";
  }
  bool bottom = false;
  for (const auto& [i, j] : notch_runs)
    bottom =
        bottom ||
        (notched[static_cast<std::size_t>(i)] - notched[static_cast<std::size_t>(j)]).norm() > 39.9;
  EXPECT_TRUE(bottom) << "the 40 mm bottom side is a chord";
  // A single edge is not: every edge of a sparse convex contour would be.
  EXPECT_TRUE(straight_runs(Polygon2{{0, 0}, {30, 0}, {30, 30}, {0, 30}}, 0.05, 10).empty());
  EXPECT_THROW(straight_runs(Polygon2{{0, 0}, {1, 0}}, 0.05, 10), InvalidInputError);
  EXPECT_THROW(straight_runs(p, 0, 10), InvalidInputError);
  EXPECT_THROW(straight_runs(p, 0.05, std::nan("")), InvalidInputError);
}

TEST(CutPlanes, DetectsTheTiltedPlaneThatCutsACylinder) {
  // Radius 20, plane tilted 20 deg through z = 30: it crosses z = 30 -+
  // 20 tan 20 = 22.7 .. 37.3, so the layers at 24, 32 (and not 16 or 40) are cut.
  CutPlane truth;
  const ContourStack st = cut_cylinder(20, 20, 30, 8, 5, &truth);
  const auto planes = detect_cut_planes(st);
  ASSERT_EQ(planes.size(), 1u);
  EXPECT_GT(planes[0].normal.dot(truth.normal), std::cos(0.01 * kPi / 180));
  EXPECT_NEAR(planes[0].offset, truth.offset, 1e-6);
  ASSERT_EQ(planes[0].chords.size(), 2u);
  EXPECT_EQ(planes[0].chords[0].layer + planes[0].chords[1].layer, 3 + 4);
  EXPECT_LT(planes[0].max_residual_mm, 1e-6);
  // Disabled, or steeper than allowed: nothing.
  CutPlaneParams off;
  off.enabled = false;
  EXPECT_TRUE(detect_cut_planes(st, off).empty());
  CutPlaneParams shallow;
  shallow.max_tilt_deg = 15;
  EXPECT_TRUE(detect_cut_planes(st, shallow).empty());
  // A contour vertex on another layer beyond the plane: within the 1 mm
  // support tolerance the plane still bounds the shape; 2 mm beyond, not.
  const HalfPlane2 h1 = half_plane_on_layer(truth, st, st.layers[1].position_mm);
  for (double beyond : {0.5, 2.0}) {
    ContourStack poked = st;
    poked.layers[1].contours[0].push_back(h1.m * (h1.c + beyond));
    EXPECT_EQ(detect_cut_planes(poked).size(), beyond < 1 ? 1u : 0u) << beyond;
  }
  // Chords bent by 0.2 mm (a hand-drawn valve line) are not chords at the
  // default 0.05 mm tolerance.
  ContourStack bent = st;
  for (auto& l : bent.layers)
    for (auto& p : l.measured)
      for (std::size_t i = 0; i < p.size(); ++i)
        p[i] += 0.2 * std::sin(0.7 * static_cast<double>(i)) * p[i].normalized();
  EXPECT_TRUE(detect_cut_planes(bent).empty());
  CutPlaneParams bad;
  bad.min_layers = 1;
  EXPECT_THROW(detect_cut_planes(st, bad), InvalidInputError);
  bad = {};
  bad.support_tolerance_mm = -1;
  EXPECT_THROW(detect_cut_planes(st, bad), InvalidInputError);
}

TEST(CutPlanes, InterpolatedSectionsOfACutCylinderAreExact) {
  // Between the layers at 24 and 32 of the cylinder above the plane's line
  // moves 8 / tan 20 = 22 mm. Walls parallel to the axis: the rule is exact
  // up to the signed-distance grid (0.5 mm; zero crossings interpolated
  // linearly: under 0.005 mm on a 20 mm circle) and three resamplings at
  // 1.5 mm (the layer contours, the walls W, the sections), each of whose
  // chords cuts the 20 mm circle by up to 1.5^2 / (8 * 20) = 0.014 mm:
  // 0.047 mm at most off the circle; the line itself is exact.
  CutPlane truth;
  const ContourStack st = cut_cylinder(20, 20, 30, 8, 5, &truth);
  CutSide a{st.layers[3].contours[0],
            half_plane_on_layer(truth, st, 24),
            st.layers[2].contours[0],
            8,
            false,
            half_plane_on_layer(truth, st, 16)};
  CutSide b{st.layers[4].contours[0], half_plane_on_layer(truth, st, 32), {}, 0, false, {}};
  const std::vector<double> ts{0.2, 0.4, 0.6, 0.8};
  const auto sections = plane_cut_interpolate(a, b, ts, 8, 1.5);
  ASSERT_EQ(sections.size(), ts.size());
  for (std::size_t k = 0; k < ts.size(); ++k) {
    const HalfPlane2 h = half_plane_on_layer(truth, st, 24 + 8 * ts[k]);
    ASSERT_EQ(sections[k].size(), 1u);
    double worst = 0;
    for (const auto& w : sections[k][0]) {
      const double on_circle = std::abs(w.norm() - 20), on_line = std::abs(h.m.dot(w) - h.c);
      worst = std::max(worst, std::min(on_circle, on_line));
      EXPECT_LT(h.m.dot(w) - h.c, 0.02);
      EXPECT_LT(w.norm() - 20, 0.02);
    }
    EXPECT_LT(worst, 0.047) << "t = " << ts[k];
    EXPECT_NEAR(area_of(sections[k]), signed_area(cut_disc(20, h)),
                0.005 * signed_area(cut_disc(20, h)));
  }
  // Without the plane the sides are what they are; bad input is rejected.
  EXPECT_THROW(plane_cut_interpolate(a, b, {1.0}, 8, 1.5), InvalidInputError);
  EXPECT_THROW(plane_cut_interpolate(a, b, ts, 0, 1.5), InvalidInputError);
  CutSide no_gap = a;
  no_gap.beyond_mm = 0;
  EXPECT_THROW(plane_cut_interpolate(no_gap, b, ts, 8, 1.5), InvalidInputError);
  // A side reaching beyond its own line: the plane does not bound it, and
  // without partial planes (on by default) the rule does
  // not apply.
  CutSide beyond = b;
  beyond.half_plane = half_plane_on_layer(truth, st, 40);
  CutPlaneParams whole_only;
  whole_only.partial_planes = false;
  EXPECT_TRUE(plane_cut_interpolate(a, beyond, ts, 8, 1.5, whole_only).empty());
}

namespace {
// The body of cut_cylinder (radius 20, plane tilted 20 deg through z = 30)
// joined by a vertical tube of radius 10 around (8, -3) up to z = 50, which
// rises through the plane as an outflow tract rises through the valve
// plane: f < 0 inside, its zero level the exact section at height z.
double body_and_tube(const Vector2d& w, double z) {
  const double t = 20 * kPi / 180;
  const double line = -w.y() * std::sin(t) + (z - 30) * std::cos(t);  // <= 0 below the plane
  const double body = std::max(w.norm() - 20, line);
  const double tube = std::max((w - Vector2d(8, -3)).norm() - 10, z - 50);
  return std::min(body, tube);
}

// Its section at z: the zero level on a 0.05 mm grid (exact on the plane's
// line, where the field is linear), resampled to 0.5 mm.
std::vector<Polygon2> body_and_tube_section(double z) {
  ScalarGrid2 g;
  g.origin = Vector2d(-26, -26);
  g.spacing = Vector2d(0.05, 0.05);
  g.nx = g.ny = 1041;
  g.values.resize(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      g.values[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
               static_cast<std::size_t>(i)] = body_and_tube(g.origin + 0.05 * Vector2d(i, j), z);
  std::vector<Polygon2> out;
  for (const auto& loop : iso_contours(g, 0.0, true, 1.0))
    out.push_back(resample_spacing(loop, 0.5));
  return out;
}
}  // namespace

TEST(CutPlanes, PartialRunsEndWhereAWallMeetsThePlane) {
  // A 40 x 30 block whose top (y = 30) is a cut, and a 10 mm lobe rising
  // through it: the top from x = 40 to 15 is a partial run (the wall at
  // x = 40 meets the line, the lobe rises at x = 15); the 5 mm stretch left
  // of the lobe is too short. No run has the whole block behind it.
  const Polygon2 block = resample_spacing(
      Polygon2{{0, 0}, {40, 0}, {40, 30}, {15, 30}, {15, 40}, {5, 40}, {5, 30}, {0, 30}}, 0.5);
  // The lobe's two sides are partial runs too (each meets the lobe's top,
  // and the block lies beyond them): chords of vertical planes, which the
  // plane detection's tilt limit leaves out. The block's and lobe's outer
  // sides have the whole polygon behind them: straight_runs'.
  const auto runs = partial_straight_runs(block, 0.05, 9);
  ASSERT_EQ(runs.size(), 3u);
  int top = 0, sides = 0;
  for (const auto& [i, j] : runs) {
    const Vector2d u = block[static_cast<std::size_t>(i)], v = block[static_cast<std::size_t>(j)];
    top += std::abs(u.y() - 30) < 1e-9 && std::abs(v.y() - 30) < 1e-9 &&
           std::abs((u - v).norm() - 25) < 1e-9;
    sides += std::abs(u.x() - v.x()) < 1e-9 &&
             (std::abs(u.x() - 5) < 1e-9 || std::abs(u.x() - 15) < 1e-9);
  }
  EXPECT_EQ(top, 1);
  EXPECT_EQ(sides, 2);
  for (const auto& [i, j] : straight_runs(block, 0.05, 9))
    EXPECT_FALSE(std::abs(block[static_cast<std::size_t>(i)].y() - 30) < 1e-9)
        << "the lobe lies beyond the top";
  // A notch's floor turns away from the region at both ends: no run.
  const Polygon2 notched = resample_spacing(
      Polygon2{{0, 0}, {40, 0}, {40, 30}, {25, 30}, {25, 10}, {15, 10}, {15, 30}, {0, 30}}, 0.5);
  for (const auto& [i, j] : partial_straight_runs(notched, 0.05, 9)) {
    const Vector2d u = notched[static_cast<std::size_t>(i)],
                   v = notched[static_cast<std::size_t>(j)];
    EXPECT_FALSE(std::abs(u.y() - 10) < 1e-9 && std::abs(v.y() - 10) < 1e-9)
        << "the notch floor is not a chord";
  }
  EXPECT_THROW(partial_straight_runs(Polygon2{{0, 0}, {1, 0}}, 0.05, 10), InvalidInputError);
}

TEST(CutPlanes, PartialPlaneUnderATubeIsFoundAndItsSectionsAreExact) {
  // Layers at z = 0, 8, ..., 48 of body_and_tube: the plane's line crosses
  // the layers at 24 and 32 (y = -16.5 and 5.5); at 32 the tube reaches
  // beyond it, and its chord (x = -19.2 .. 2.7) ends where the tube rises;
  // at 40 and 48 only the tube is left, wholly beyond it.
  ContourStack st;
  st.group = "test";
  for (int k = 0; k < 7; ++k) {
    StackLayer l;
    l.position_mm = 8.0 * k;
    l.measured = body_and_tube_section(l.position_mm);
    ASSERT_EQ(l.measured.size(), 1u) << "z = " << l.position_mm;
    for (const auto& p : l.measured) l.contours.push_back(resample_spacing(p, 1.5));
    st.layers.push_back(l);
  }
  CutPlaneParams partial;
  partial.partial_planes = true;
  const auto planes = detect_cut_planes(st, partial);
  ASSERT_EQ(planes.size(), 1u);
  const double t = 20 * kPi / 180;
  EXPECT_GT(planes[0].normal.dot(Vector3d(0, -std::sin(t), std::cos(t))),
            std::cos(0.01 * kPi / 180));
  EXPECT_TRUE(planes[0].partial);
  EXPECT_EQ(detect_cut_planes(st).size(), 1u) << "on by default";
  CutPlaneParams whole_only = partial;
  whole_only.partial_planes = false;
  EXPECT_TRUE(detect_cut_planes(st, whole_only).empty());
  // A pixel trace's density of evidence is not enough.
  CutPlaneParams sparse = partial;
  sparse.partial_max_vertex_spacing_mm = 0.4;
  EXPECT_TRUE(detect_cut_planes(st, sparse).empty());
  // Across the gap 24 -> 32: the line moves 22 mm; body and tube walls are
  // vertical, so the rule is exact but for the 0.75 mm grid of its fields:
  // the iso-line of their min / max cuts the corners where tube wall and
  // line meet by up to half a cell's diagonal, 0.53 mm (measured 0.33 mm);
  // the area within 1 %.
  const CutPlane& cp = planes[0];
  CutSide a{st.layers[3].measured[0],
            half_plane_on_layer(cp, st, 24),
            st.layers[2].measured[0],
            8,
            false,
            half_plane_on_layer(cp, st, 16)};
  CutSide b{st.layers[4].measured[0],
            half_plane_on_layer(cp, st, 32),
            st.layers[5].measured[0],
            8,
            false,
            half_plane_on_layer(cp, st, 40)};
  const std::vector<double> ts{0.25, 0.5, 0.75};
  const auto sections = plane_cut_interpolate(a, b, ts, 8, 1.5, partial);
  ASSERT_EQ(sections.size(), ts.size());
  for (std::size_t k = 0; k < ts.size(); ++k) {
    const double z = 24 + 8 * ts[k];
    const auto exact = body_and_tube_section(z);
    double worst = 0;
    for (const auto& poly : sections[k])
      for (const auto& w : poly) {
        double d = 1e300;
        for (const auto& e : exact) d = std::min(d, distance_to_boundary(w, e));
        worst = std::max(worst, d);
      }
    EXPECT_LT(worst, 0.53) << "z = " << z;
    EXPECT_NEAR(area_of(sections[k]), area_of(exact), 0.01 * area_of(exact)) << "z = " << z;
  }
  // Without partial planes the rule does not apply here.
  EXPECT_TRUE(plane_cut_interpolate(a, b, ts, 8, 1.5, whole_only).empty());
}

TEST(CutPlanes, ClippingACrescentAcrossBothHornsLeavesTwoPieces) {
  // A crescent: the disc of 30 mm less the disc of 25 mm about (10, 0); its
  // horns meet at (18.75, +-23.42). The half-plane x >= 15 keeps the two horn
  // tips, apart.
  const Vector2d tip(18.75, std::sqrt(900 - 18.75 * 18.75));
  const double outer = std::atan2(tip.y(), tip.x()), inner = std::atan2(tip.y(), tip.x() - 10);
  Polygon2 ring;
  for (int i = 0; i <= 600; ++i) {  // outer arc, CCW from the upper horn to the lower one
    const double a = outer + (2 * kPi - 2 * outer) * i / 600;
    ring.push_back(30 * Vector2d(std::cos(a), std::sin(a)));
  }
  for (int i = 1; i < 500; ++i) {  // inner arc, clockwise about (10, 0) back to the upper horn
    const double a = 2 * kPi - inner - (2 * kPi - 2 * inner) * i / 500;
    ring.push_back(Vector2d(10, 0) + 25 * Vector2d(std::cos(a), std::sin(a)));
  }
  ASSERT_GT(signed_area(ring), 0);
  ASSERT_EQ(find_self_intersection(ring).first, -1);
  const HalfPlane2 h{{-1, 0}, -15};  // -x <= -15
  const auto pieces = clip_to_half_plane(ring, h);
  ASSERT_EQ(pieces.size(), 2u);
  // The crescent's area where x >= 15, counted in 0.05 mm cells (the
  // polygon's chords cut its circles by under 0.001 mm).
  double expected = 0;
  for (double x = 15.025; x < 30; x += 0.05)
    for (double y = -30; y < 30; y += 0.05)
      if (Vector2d(x, y).norm() <= 30 && (Vector2d(x, y) - Vector2d(10, 0)).norm() > 25)
        expected += 0.0025;
  EXPECT_NEAR(area_of(pieces), expected, 0.01 * expected);
  for (const auto& piece : pieces) {
    EXPECT_GT(signed_area(piece), 0);
    EXPECT_EQ(find_self_intersection(piece).first, -1);
    for (const auto& w : piece) EXPECT_GE(w.x(), 15 - 1e-9);
  }
  // All inside: the polygon itself; all outside: nothing.
  EXPECT_EQ(clip_to_half_plane(ring, {{-1, 0}, 40}).at(0).size(), ring.size());
  EXPECT_TRUE(clip_to_half_plane(ring, {{-1, 0}, -40}).empty());
  EXPECT_THROW(clip_to_half_plane(Polygon2{{0, 0}, {1, 0}}, h), InvalidInputError);
}

TEST(CutPlanes, CrescentValvePlaneIsFoundAndFollowed) {
  // The crescent phantom's 15 deg valve plane (normal (0, -sin 15, cos 15)
  // in its own frame, identity pose) cuts its three basal slices at 8 mm;
  // the three gaps below them are interpolated across it.
  const auto series = test_support::exact_series("crescent-rv");
  const auto sets = frame_point_sets(series.contours, 0);
  ASSERT_EQ(sets.size(), 1u);
  ASSERT_EQ(sets[0].cut_planes.size(), 1u);
  const Vector3d n(0, -std::sin(15 * kPi / 180), std::cos(15 * kPi / 180));
  EXPECT_GT(std::abs(sets[0].cut_planes[0].normal.dot(n)), std::cos(0.01 * kPi / 180));
  EXPECT_EQ(sets[0].cut_planes[0].chords.size(), 3u);
  int across = 0;
  for (const auto& g : sets[0].gaps) across += g.plane_cut_interpolated;
  EXPECT_EQ(across, 3);
}

TEST(CutPlanes, RealCasesUsePlanesOnlyAtTheBase) {
  // biv-me RV contours are open at the valves; the reader closes them with
  // straight joins, which on consecutive basal slices can bound the shape
  // like a valve plane. A plane through straight stretches in the
  // mid-ventricle would cut other slices' contours and is no cut; joins of
  // apical contours can bound the apex, and planes there are not used.
  // Measured: one plane in the 50 frames, on the dense case's
  // frame 18 (its two most basal slices, tilted 6 deg from them; that
  // frame's volume 254.2 -> 252.6 mL).
  int planes = 0;
  for (const char* name : {"bivme-patient1-dense", "bivme-patient1-sparse"}) {
    const auto set = read_contours(test_paths::shared_data() + "/" + name);
    for (int f = 0; f < static_cast<int>(set.frames.size()); ++f)
      for (const auto& ps : frame_point_sets(set, f)) {
        int measured = 0;
        for (const auto& pl : ps.planes) measured += pl.measured ? 1 : 0;
        for (const auto& cp : ps.cut_planes) {
          ++planes;
          for (const auto& ch : cp.chords) {
            const int from_base = ps.base_is_first ? ch.layer : measured - 1 - ch.layer;
            EXPECT_LT(2 * from_base, measured) << name << " frame " << f;
          }
        }
      }
  }
  EXPECT_LE(planes, 1);
}

TEST(CutPlanes, ParametersRoundTripAndAreChecked) {
  ReconParams p;
  p.points.cut_planes.enabled = false;
  p.points.cut_planes.min_chord_mm = 12;
  p.points.cut_planes.max_tilt_deg = 45;
  p.points.cut_planes.support_tolerance_mm = 0.5;
  p.points.cut_planes.partial_planes = false;
  p.points.cut_planes.partial_max_vertex_spacing_mm = 0.6;
  const ReconParams q = recon_params_from_json(to_json(p), "test");
  EXPECT_FALSE(q.points.cut_planes.partial_planes);
  EXPECT_EQ(q.points.cut_planes.partial_max_vertex_spacing_mm, 0.6);
  const ReconParams defaults;
  EXPECT_TRUE(defaults.points.cut_planes.partial_planes);
  EXPECT_FALSE(q.points.cut_planes.enabled);
  EXPECT_EQ(q.points.cut_planes.min_chord_mm, 12);
  EXPECT_EQ(q.points.cut_planes.max_tilt_deg, 45);
  EXPECT_EQ(q.points.cut_planes.support_tolerance_mm, 0.5);
  for (const char* bad : {R"({"points": {"cut_planes": {"min_layers": 1}}})",
                          R"({"points": {"cut_planes": {"max_tilt_deg": 90}}})",
                          R"({"points": {"cut_planes": {"line_tolerance_mm": 0}}})",
                          R"({"points": {"cut_planes": {"partial_max_vertex_spacing_mm": 0}}})",
                          R"({"points": {"cut_planes": {"tilt": 10}}})"})
    EXPECT_THROW(recon_params_from_json(nlohmann::json::parse(bad), "test"), InvalidInputError)
        << bad;
}
