// The intermediate layers between matched contours: along the point
// correspondence, by shape, by sweep, across a planar cut (PointSetBuilder).
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>

#include "points/correspondence.h"
#include "points/cut_planes.h"
#include "points/long_axis_extension.h"
#include "points/medial_axis.h"
#include "points/point_set_builder.h"
#include "points/sweep_interpolation.h"
#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

void PointSetBuilder::interpolate_gap(std::size_t k) {
  const double s0 = layers_[k].position_mm, s1 = layers_[k + 1].position_mm, h = s1 - s0;
  const int n_int = std::max(0, static_cast<int>(std::lround(h / layer_spacing_)) - 1);
  if (n_int == 0) return;
  Levels inter(static_cast<std::size_t>(n_int));
  for (std::size_t i = 0; i < layers_[k].contours.size(); ++i)
    if (up_[k][i] >= 0) interpolate_pair(k, i, static_cast<std::size_t>(up_[k][i]), n_int, inter);
  // Branching: shape-based interpolation of the signed distance of the union.
  for (const auto& [ia, ib] : branch_groups_[k]) {
    std::vector<Polygon2> pa, pb;
    for (int i : ia) pa.push_back(layers_[k].contours[static_cast<std::size_t>(i)]);
    for (int j : ib) pb.push_back(layers_[k + 1].contours[static_cast<std::size_t>(j)]);
    shape_based(pa, pb, false, n_int, inter);
  }
  for (int t = 1; t <= n_int; ++t) {
    auto& polys = inter[static_cast<std::size_t>(t - 1)];
    if (polys.empty()) continue;
    const double s = s0 + h * t / (n_int + 1);
    const int plane = add_plane(s, polys, false);
    for (const auto& p : polys) add_contour_points(p, s, PointKind::Interpolated, plane);
  }
}

void PointSetBuilder::shape_based(const std::vector<Polygon2>& pa, const std::vector<Polygon2>& pb,
                                  bool slide, int n_int, Levels& inter) const {
  auto moved = [](std::vector<Polygon2> polys, const Vector2d& d) {
    for (auto& poly : polys)
      for (auto& q : poly) q += d;
    return polys;
  };
  const Vector2d delta =
      slide ? Vector2d(area_centroid(pb[0]) - area_centroid(pa[0])) : Vector2d::Zero();
  Vector2d lo = pa[0][0], hi = pa[0][0];
  bounds_of(pa, lo, hi);
  bounds_of(pb, lo, hi);
  bounds_of(moved(pa, delta), lo, hi);
  bounds_of(moved(pb, -delta), lo, hi);
  const double gh = 0.5 * spacing_;
  lo -= Vector2d::Constant(4 * gh);
  hi += Vector2d::Constant(4 * gh);
  const auto ga0 = signed_distance_grid(pa, lo, hi, gh);
  const auto gb0 = signed_distance_grid(pb, lo, hi, gh);
  for (int t = 1; t <= n_int; ++t) {
    const double tt = static_cast<double>(t) / (n_int + 1);
    const auto ga = slide ? signed_distance_grid(moved(pa, tt * delta), lo, hi, gh) : ga0;
    const auto gb = slide ? signed_distance_grid(moved(pb, -(1 - tt) * delta), lo, hi, gh) : gb0;
    ScalarGrid2 g = ga;
    for (std::size_t q = 0; q < g.values.size(); ++q)
      g.values[q] = (1 - tt) * ga.values[q] + tt * gb.values[q];
    for (auto& poly : iso_contours(g, 0.0, true, gh * gh))
      if (signed_area(poly) > 0)
        inter[static_cast<std::size_t>(t - 1)].push_back(resample_spacing(poly, spacing_));
  }
}

std::function<bool(const Vector2d&)> PointSetBuilder::on_cut(std::size_t layer,
                                                             std::size_t c) const {
  const int pl = cut_plane_of_[layer][c];
  if (pl < 0) return [](const Vector2d&) { return false; };
  const HalfPlane2 hp = half_plane_on_layer(out_.cut_planes[static_cast<std::size_t>(pl)], stack_,
                                            layers_[layer].position_mm);
  const double tol = 2 * params_.cut_planes.line_tolerance_mm;
  return [hp, tol](const Vector2d& x) { return std::abs(hp.m.dot(x) - hp.c) <= tol; };
}

HermiteEnds PointSetBuilder::hermite_ends(std::size_t k, std::size_t i, std::size_t j) const {
  const double s0 = layers_[k].position_mm, s1 = layers_[k + 1].position_mm, h = s1 - s0;
  const ArcLengthCurve c0(layers_[k].contours[i]);
  const ArcLengthCurve c1(layers_[k + 1].contours[j]);
  const ContourCorrespondence& c01 = corr_up_[k][i];
  const bool has_prev = k > 0 && down_[k][i] >= 0;
  const bool has_next = k + 2 < K_ && up_[k + 1][j] >= 0;
  std::unique_ptr<ArcLengthCurve> cp, cn;
  const ContourCorrespondence *cprev = nullptr, *cnext = nullptr;
  double sp = 0, sn = 0;
  if (has_prev) {
    const int ip = down_[k][i];
    cp = std::make_unique<ArcLengthCurve>(layers_[k - 1].contours[static_cast<std::size_t>(ip)]);
    cprev = &corr_up_[k - 1][static_cast<std::size_t>(ip)];
    sp = layers_[k - 1].position_mm;
  }
  if (has_next) {
    const int jn = up_[k + 1][j];
    cn = std::make_unique<ArcLengthCurve>(layers_[k + 2].contours[static_cast<std::size_t>(jn)]);
    cnext = &corr_up_[k + 1][j];
    sn = layers_[k + 2].position_mm;
  }
  const auto prev_on_cut =
      has_prev ? on_cut(k - 1, static_cast<std::size_t>(down_[k][i])) : nullptr;
  const auto next_on_cut =
      has_next ? on_cut(k + 2, static_cast<std::size_t>(up_[k + 1][j])) : nullptr;
  const std::size_t n = c01.fa.size() - 1;
  HermiteEnds e{std::vector<Vector2d>(n), std::vector<Vector2d>(n), std::vector<Vector2d>(n),
                std::vector<Vector2d>(n)};
  for (std::size_t q = 0; q < n; ++q) {
    e.P0[q] = c0.at(c01.fa[q]);
    e.P1[q] = c1.at(c01.fb[q]);
    const Vector2d chord = (e.P1[q] - e.P0[q]) / h;
    e.M0[q] = e.M1[q] = chord;
    if (has_prev) {
      const Vector2d x = cp->at(cprev->a_of_b(c01.fa[q]));
      if (!prev_on_cut(x)) e.M0[q] = (e.P1[q] - x) / (s1 - sp);
    }
    if (has_next) {
      const Vector2d x = cn->at(cnext->b_of_a(c01.fb[q]));
      if (!next_on_cut(x)) e.M1[q] = (x - e.P0[q]) / (sn - s0);
    }
  }
  return e;
}

void PointSetBuilder::interpolate_pair(std::size_t k, std::size_t i, std::size_t j, int n_int,
                                       Levels& inter) {
  const double h = gap_of(k);
  if (interpolate_across_cut(k, i, j, n_int, inter)) return;
  // The Hermite ends (a pure function of the matching) only where the cut
  // rule did not apply.
  const HermiteEnds e = hermite_ends(k, i, j);
  if (sweep(k, i, j, e, n_int, inter)) return;
  // Every intermediate contour from the correspondence, or none: where
  // one would self-intersect even linearly (a thin crescent shrinking
  // toward the apex, its horns moving), the pair is interpolated by
  // shape instead, so that the gap never goes without layers.
  std::vector<Polygon2> by_correspondence;
  for (int t = 1; t <= n_int; ++t) {
    Polygon2 section =
        hermite_section(e.P0, e.P1, e.M0, e.M1, h, static_cast<double>(t) / (n_int + 1), spacing_);
    if (section.empty()) break;
    by_correspondence.push_back(std::move(section));
  }
  if (static_cast<int>(by_correspondence.size()) == n_int) {
    for (int t = 1; t <= n_int; ++t)
      inter[static_cast<std::size_t>(t - 1)].push_back(
          std::move(by_correspondence[static_cast<std::size_t>(t - 1)]));
    return;
  }
  ++out_.gaps[k].shape_interpolated;
  const bool slide = std::find(proximity_[k].begin(), proximity_[k].end(), static_cast<int>(i)) !=
                     proximity_[k].end();
  shape_based({layers_[k].contours[i]}, {layers_[k + 1].contours[j]}, slide, n_int, inter);
}

bool PointSetBuilder::interpolate_across_cut(std::size_t k, std::size_t i, std::size_t j, int n_int,
                                             Levels& inter) {
  const double s0 = layers_[k].position_mm, s1 = layers_[k + 1].position_mm, h = s1 - s0;
  int pl = cut_plane_of_[k][i];
  const int pl_up = cut_plane_of_[k + 1][j];
  auto travel = [&](int q) {
    const CutPlane& c = out_.cut_planes[static_cast<std::size_t>(q)];
    return std::abs(half_plane_on_layer(c, stack_, s1).c - half_plane_on_layer(c, stack_, s0).c);
  };
  if (pl < 0 || (pl_up >= 0 && pl_up != pl && travel(pl_up) > travel(pl))) pl = pl_up;
  if (pl < 0) return false;
  const CutPlane& cp = out_.cut_planes[static_cast<std::size_t>(pl)];
  const std::vector<double> ts = fractions(n_int);
  // The drawn contours (on the chord's ends the resampled ones cut the
  // corners by up to a spacing).
  auto drawn = [&](std::size_t layer, std::size_t c) -> const Polygon2& {
    return layers_[layer].drawn()[c];
  };
  CutSide lower{drawn(k, i), half_plane_on_layer(cp, stack_, s0), {}, 0, false, {}};
  CutSide upper{drawn(k + 1, j), half_plane_on_layer(cp, stack_, s1), {}, 0, false, {}};
  if (k > 0 && down_[k][i] >= 0) {
    const auto ip = static_cast<std::size_t>(down_[k][i]);
    lower.beyond = drawn(k - 1, ip);
    lower.beyond_mm = s0 - layers_[k - 1].position_mm;
    lower.beyond_half_plane = half_plane_on_layer(cp, stack_, layers_[k - 1].position_mm);
    lower.beyond_is_cut = cut_plane_of_[k - 1][ip] >= 0;
  }
  if (k + 2 < K_ && up_[k + 1][j] >= 0) {
    const auto jn = static_cast<std::size_t>(up_[k + 1][j]);
    upper.beyond = drawn(k + 2, jn);
    upper.beyond_mm = layers_[k + 2].position_mm - s1;
    upper.beyond_half_plane = half_plane_on_layer(cp, stack_, layers_[k + 2].position_mm);
    upper.beyond_is_cut = cut_plane_of_[k + 2][jn] >= 0;
  }
  // Sides reaching beyond a whole plane's line (noisy contours poking
  // through a valve plane) are left to the other rules; the split into the
  // two structures is for partial planes.
  CutPlaneParams cut_params = params_.cut_planes;
  cut_params.partial_planes = cut_params.partial_planes && cp.partial;
  const auto cut = plane_cut_interpolate(lower, upper, ts, h, spacing_, cut_params, corr_params_);
  if (cut.size() != ts.size()) return false;
  for (int t = 1; t <= n_int; ++t)
    for (const auto& poly : cut[static_cast<std::size_t>(t - 1)])
      inter[static_cast<std::size_t>(t - 1)].push_back(poly);
  ++out_.gaps[k].plane_cut_interpolated;
  return true;
}

bool PointSetBuilder::sweep(std::size_t k, std::size_t i, std::size_t j, const HermiteEnds& e,
                            int n_int, Levels& inter) {
  const double h = gap_of(k);
  double displacement = 0;
  for (std::size_t q = 0; q < e.P0.size(); ++q)
    displacement = std::max(displacement, (e.P1[q] - e.P0[q]).norm());
  if (!(params_.sweep_slope > 0 && displacement > params_.sweep_slope * h)) return false;
  const std::vector<double> ts = fractions(n_int);
  const auto swept = sweep_interpolate({layers_[k].contours[i]}, {layers_[k + 1].contours[j]}, ts);
  if (swept.size() != ts.size() ||
      std::any_of(swept.begin(), swept.end(), [](const auto& p) { return p.empty(); }))
    return false;
  for (int t = 1; t <= n_int; ++t)
    for (const auto& poly : swept[static_cast<std::size_t>(t - 1)])
      inter[static_cast<std::size_t>(t - 1)].push_back(resample_spacing(poly, spacing_));
  ++out_.gaps[k].sweep_interpolated;
  return true;
}

}  // namespace rvbench::recon
