#include "recon/points/point_set.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>

#include "metrics/core/errors.h"
#include "recon/points/correspondence.h"
#include "recon/points/cut_planes.h"
#include "recon/geometry/iso_contour.h"
#include "recon/points/medial_axis.h"
#include "recon/points/sweep_interpolation.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

PointCloud DensePointSet::to_cloud() const {
  PointCloud c;
  c.points = points;
  auto& kind = c.point_data["kind"];
  auto& plane = c.point_data["plane"];
  for (std::size_t i = 0; i < points.size(); ++i) {
    kind.push_back(static_cast<double>(kinds[i]));
    plane.push_back(plane_of_point[i]);
  }
  return c;
}

namespace {

void bounds_of(const std::vector<Polygon2>& polys, Vector2d& lo, Vector2d& hi) {
  for (const auto& p : polys)
    for (const auto& q : p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
}

struct Builder {
  const ContourStack& stack;
  const PointSetParams& params;
  DensePointSet out;
  double spacing = 1.5;  // in-plane resampling spacing

  void add_point(const Vector2d& w, double s, PointKind kind, int plane) {
    out.points.push_back(stack.to_patient(w, s));
    out.kinds.push_back(kind);
    out.plane_of_point.push_back(plane);
  }
  int add_plane(double s, std::vector<Polygon2> contours, bool measured) {
    out.planes.push_back({s, std::move(contours), measured});
    return static_cast<int>(out.planes.size()) - 1;
  }
  void add_contour_points(const Polygon2& p, double s, PointKind kind, int plane) {
    for (const auto& q : p) add_point(q, s, kind, plane);
  }

  // Dome over `contour` (at position s0) toward direction dir (+1/-1), height
  // d. Height over w: d * (delta/delta_max) * (2 - delta/delta_max), delta
  // the distance to the boundary (its ridge is the medial axis): a
  // paraboloid over the medial axis, exact for a paraboloidal apex. Every
  // point also shifts by `lean` times its share of the height, so the dome
  // leans and its top stands `lean` away (the apex's offset from the pole).
  void add_dome(const Polygon2& contour, double s0, int dir, double d, const Vector2d& lean = Vector2d::Zero()) {
    const double h = params.cap_grid_mm > 0 ? params.cap_grid_mm : spacing;
    Vector2d lo = contour.front(), hi = contour.front();
    bounds_of({contour}, lo, hi);
    std::vector<std::pair<Vector2d, double>> inner;
    double dmax = 0;
    for (double y = lo.y() + 0.5 * h; y < hi.y(); y += h)
      for (double x = lo.x() + 0.5 * h; x < hi.x(); x += h) {
        const Vector2d w(x, y);
        if (!point_in_polygon(w, contour)) continue;
        const double delta = distance_to_boundary(w, contour);
        if (delta < 0.3 * h) continue;  // too close to the rim: the rim points cover it
        inner.emplace_back(w, delta);
        dmax = std::max(dmax, delta);
      }
    if (inner.empty() || dmax <= 0) return;
    for (const auto& [w, delta] : inner) {
      const double r = delta / dmax;
      const double height = d * r * (2 - r);
      add_point(w + lean * (height / d), s0 + dir * height, PointKind::Extrapolated, -1);
    }
  }
};

}  // namespace

DensePointSet build_point_set(const ContourStack& stack, const PointSetParams& params) {
  if (stack.layers.size() < 2)
    throw InvalidInputError("group " + stack.group + ": " + std::to_string(stack.layers.size()) +
                            " contoured slice(s); at least two parallel slices are needed for a 3D reconstruction");
  if (params.base_end != "auto" && params.base_end != "first" && params.base_end != "last")
    throw InvalidInputError("base_end must be auto, first or last");
  if (!(params.base_extension_fraction >= 0 && params.base_extension_fraction <= 2))
    throw InvalidInputError("base_extension_fraction must lie in [0, 2]");
  if (!(params.apex_min_fraction >= 0 && params.apex_max_fraction >= params.apex_min_fraction))
    throw InvalidInputError("apex fractions must satisfy 0 <= min <= max");
  if (!(params.apex_tip_fraction > 0 && params.apex_tip_fraction <= 1))
    throw InvalidInputError("apex_tip_fraction must lie in (0, 1]");
  if (params.correspondence != "matched-normals" && params.correspondence != "minimal-area" &&
      params.correspondence != "arc-length")
    throw InvalidInputError("correspondence must be matched-normals, minimal-area or arc-length, not '" +
                            params.correspondence + "'");
  CorrespondenceParams corr_params;
  corr_params.method = params.correspondence == "arc-length"     ? CorrespondenceMethod::arc_length
                       : params.correspondence == "minimal-area" ? CorrespondenceMethod::minimal_area
                                                                 : CorrespondenceMethod::matched_normals;
  if (!(params.normal_weight >= 0) || !std::isfinite(params.normal_weight))
    throw InvalidInputError("normal_weight must be finite and >= 0");
  corr_params.normal_weight = params.normal_weight;
  if (!(params.sweep_slope >= 0) || !std::isfinite(params.sweep_slope))
    throw InvalidInputError("sweep_slope must be finite and >= 0 (0: no sweep)");
  Builder b{stack, params, {}};
  auto& out = b.out;
  out.group = stack.group;
  out.origin = stack.origin;
  out.u = stack.u;
  out.v = stack.v;
  out.normal = stack.normal;
  const auto& layers = stack.layers;
  const std::size_t K = layers.size();
  // In-plane spacing from the resampled contours.
  {
    double len = 0;
    std::size_t count = 0;
    for (const auto& l : layers)
      for (const auto& c : l.contours) {
        len += perimeter(c);
        count += c.size();
      }
    b.spacing = len / static_cast<double>(count);
  }
  std::vector<double> gaps;
  for (std::size_t k = 1; k < K; ++k) gaps.push_back(layers[k].position_mm - layers[k - 1].position_mm);
  {
    auto g = gaps;
    std::nth_element(g.begin(), g.begin() + g.size() / 2, g.end());
    out.slice_spacing_mm = g[g.size() / 2];
  }
  const double layer_spacing = params.layer_spacing_mm > 0 ? params.layer_spacing_mm : b.spacing;

  // Base end.
  auto layer_area = [&](std::size_t k) {
    double a = 0;
    for (const auto& c : layers[k].contours) a += signed_area(c);
    return a;
  };
  if (params.base_end == "first") out.base_is_first = true;
  else if (params.base_end == "last") out.base_is_first = false;
  else out.base_is_first = layer_area(0) + (K > 2 ? layer_area(1) : 0) >= layer_area(K - 1) + (K > 2 ? layer_area(K - 2) : 0);

  // Measured layers: points and constraint planes.
  std::vector<int> plane_of_layer(K);
  for (std::size_t k = 0; k < K; ++k) {
    // Measured layers keep the drawn vertices (exactly on the contour);
    // resampled copies drive matching and interpolation.
    const auto& drawn = layers[k].drawn();
    plane_of_layer[k] = b.add_plane(layers[k].position_mm, drawn, true);
    for (const auto& c : drawn) b.add_contour_points(c, layers[k].position_mm, PointKind::Measured, plane_of_layer[k]);
  }

  // Matching between neighbouring layers: overlap graph per gap.
  // match[k][i] = index of the 1-1 partner in layer k+1 of contour i of layer k, or -1.
  std::vector<std::vector<int>> up(K), down(K);
  auto gap_of = [&](std::size_t k) { return layers[k + 1].position_mm - layers[k].position_mm; };
  std::vector<std::vector<ContourCorrespondence>> corr_up(K);  // per 1-1 pair, indexed by the lower contour
  std::vector<std::vector<int>> proximity(K);  // lower contours of proximity pairs, per gap
  std::vector<std::vector<std::pair<std::vector<int>, std::vector<int>>>> branch_groups(K);
  for (std::size_t k = 0; k < K; ++k) {
    up[k].assign(layers[k].contours.size(), -1);
    down[k].assign(layers[k].contours.size(), -1);
    corr_up[k].resize(layers[k].contours.size());
  }
  for (std::size_t k = 0; k + 1 < K; ++k) {
    const auto& A = layers[k].contours;
    const auto& B = layers[k + 1].contours;
    const std::size_t na = A.size(), nb = B.size();
    std::vector<std::vector<int>> adj(na + nb);
    for (std::size_t i = 0; i < na; ++i)
      for (std::size_t j = 0; j < nb; ++j)
        if (regions_overlap(A[i], B[j])) {
          adj[i].push_back(static_cast<int>(na + j));
          adj[na + j].push_back(static_cast<int>(i));
        }
    GapMatch gm;
    gm.lower_layer = static_cast<int>(k);
    std::vector<int> comp(na + nb, -1);
    for (std::size_t s = 0; s < na + nb; ++s) {
      if (comp[s] >= 0) continue;
      std::vector<int> todo{static_cast<int>(s)}, members;
      comp[s] = static_cast<int>(s);
      while (!todo.empty()) {
        const int x = todo.back();
        todo.pop_back();
        members.push_back(x);
        for (int y : adj[static_cast<std::size_t>(x)])
          if (comp[static_cast<std::size_t>(y)] < 0) {
            comp[static_cast<std::size_t>(y)] = static_cast<int>(s);
            todo.push_back(y);
          }
      }
      std::vector<int> ia, ib;
      for (int x : members) (x < static_cast<int>(na) ? ia : ib).push_back(x < static_cast<int>(na) ? x : x - static_cast<int>(na));
      if (ia.size() == 1 && ib.size() == 1) {
        up[k][static_cast<std::size_t>(ia[0])] = ib[0];
        down[k + 1][static_cast<std::size_t>(ib[0])] = ia[0];
        corr_up[k][static_cast<std::size_t>(ia[0])] =
            correspond_contours(A[static_cast<std::size_t>(ia[0])], B[static_cast<std::size_t>(ib[0])], gap_of(k), corr_params);
        ++gm.pairs;
      } else if (!ia.empty() && !ib.empty()) {
        branch_groups[k].push_back({ia, ib});
        ++gm.branchings;
      }
    }
    // Proximity pairs among the contours that overlap nothing across the gap.
    const double reach = params.proximity_match_fraction * (layers[k + 1].position_mm - layers[k].position_mm);
    auto lonely = [&](std::size_t x) { return adj[x].empty(); };
    auto gap_between = [&](const Polygon2& a, const Polygon2& c) {
      double d = 1e300;
      for (const auto& q : a) d = std::min(d, distance_to_boundary(q, c));
      return d;
    };
    std::vector<int> near_b(na, -1), near_count_b(nb, 0), near_a(nb, -1);
    std::vector<int> near_count_a(na, 0);
    if (reach > 0)
      for (std::size_t i = 0; i < na; ++i) {
        if (!lonely(i)) continue;
        for (std::size_t j = 0; j < nb; ++j) {
          if (!lonely(na + j) || gap_between(A[i], B[j]) > reach) continue;
          ++near_count_a[i];
          ++near_count_b[j];
          near_b[i] = static_cast<int>(j);
          near_a[j] = static_cast<int>(i);
        }
      }
    for (std::size_t i = 0; i < na; ++i) {
      const int j = near_b[i];
      if (near_count_a[i] != 1 || near_count_b[static_cast<std::size_t>(j)] != 1) continue;
      up[k][i] = j;
      down[k + 1][static_cast<std::size_t>(j)] = static_cast<int>(i);
      corr_up[k][i] = correspond_contours(A[i], B[static_cast<std::size_t>(j)], gap_of(k), corr_params);
      proximity[k].push_back(static_cast<int>(i));
      ++gm.pairs;
      ++gm.proximity_pairs;
    }
    for (std::size_t i = 0; i < na; ++i) gm.ends += lonely(i) && up[k][i] < 0;
    for (std::size_t j = 0; j < nb; ++j) gm.ends += lonely(na + j) && down[k + 1][j] < 0;
    out.gaps.push_back(gm);
  }

  // Interpolation.
  if (params.interpolate) {
    // Planar cuts: the plane holding a chord of each measured contour, or -1.
    // Valve planes and the outflow tract's end are at the base: a plane held
    // by chords in the apical half (straight joins of small apical contours)
    // is not used.
    out.cut_planes = detect_cut_planes(stack, params.cut_planes);
    std::erase_if(out.cut_planes, [&](const CutPlane& cp) {
      return std::any_of(cp.chords.begin(), cp.chords.end(), [&](const Chord& ch) {
        const auto from_base = static_cast<std::size_t>(out.base_is_first ? ch.layer : static_cast<int>(K) - 1 - ch.layer);
        return 2 * from_base >= K;
      });
    });
    std::vector<std::vector<int>> cut_plane_of(K);
    for (std::size_t k = 0; k < K; ++k) cut_plane_of[k].assign(layers[k].contours.size(), -1);
    // Every contour that reaches a plane's line is cut by it, whether or not
    // its chord there is long enough to have found the plane; one that lies
    // wholly beyond a partial plane's line (the second structure, above the
    // first's valve plane) is not, and a partial plane cuts only the
    // contours with a chord on it. Where several planes cut a contour, the
    // one with a chord on it comes first.
    const double tol = 2 * params.cut_planes.line_tolerance_mm;
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t pl = 0; pl < out.cut_planes.size(); ++pl)
        for (std::size_t k = 0; k < K; ++k) {
          const CutPlane& cp = out.cut_planes[pl];
          const HalfPlane2 hp = half_plane_on_layer(cp, stack, layers[k].position_mm);
          for (std::size_t i = 0; i < layers[k].contours.size(); ++i) {
            int& slot = cut_plane_of[k][i];
            if (slot >= 0) continue;
            const bool chorded = std::any_of(cp.chords.begin(), cp.chords.end(), [&](const Chord& ch) {
              return ch.layer == static_cast<int>(k) && ch.contour == static_cast<int>(i);
            });
            // A partial plane's line crosses the other structure wherever it
            // runs: only contours with a chord on it are cut.
            if ((pass == 0 || cp.partial) && !chorded) continue;
            const Polygon2& c = layers[k].contours[i];
            if (reach_beyond(c, hp) > -tol && reach_beyond(c, HalfPlane2{-hp.m, -hp.c}) > -tol) slot = static_cast<int>(pl);
          }
        }
    for (std::size_t k = 0; k + 1 < K; ++k) {
      const double s0 = layers[k].position_mm, s1 = layers[k + 1].position_mm, h = s1 - s0;
      const int n_int = std::max(0, static_cast<int>(std::lround(h / layer_spacing)) - 1);
      if (n_int == 0) continue;
      std::vector<std::vector<Polygon2>> inter(static_cast<std::size_t>(n_int));
      // Shape-based interpolation: the zero level of the blended signed
      // distances of the two sides (Herman et al. 1992).
      // For regions that do not overlap (proximity pairs), each side is first
      // moved by its share of the offset between the area centroids, so the
      // blend slides from one to the other instead of vanishing between them.
      auto shape_based = [&](const std::vector<Polygon2>& pa, const std::vector<Polygon2>& pb, bool slide) {
        auto moved = [](std::vector<Polygon2> polys, const Vector2d& d) {
          for (auto& poly : polys)
            for (auto& q : poly) q += d;
          return polys;
        };
        const Vector2d delta = slide ? Vector2d(area_centroid(pb[0]) - area_centroid(pa[0])) : Vector2d::Zero();
        Vector2d lo = pa[0][0], hi = pa[0][0];
        bounds_of(pa, lo, hi);
        bounds_of(pb, lo, hi);
        bounds_of(moved(pa, delta), lo, hi);
        bounds_of(moved(pb, -delta), lo, hi);
        const double gh = 0.5 * b.spacing;
        lo -= Vector2d::Constant(4 * gh);
        hi += Vector2d::Constant(4 * gh);
        const auto ga0 = signed_distance_grid(pa, lo, hi, gh);
        const auto gb0 = signed_distance_grid(pb, lo, hi, gh);
        for (int t = 1; t <= n_int; ++t) {
          const double tt = static_cast<double>(t) / (n_int + 1);
          const auto ga = slide ? signed_distance_grid(moved(pa, tt * delta), lo, hi, gh) : ga0;
          const auto gb = slide ? signed_distance_grid(moved(pb, -(1 - tt) * delta), lo, hi, gh) : gb0;
          ScalarGrid2 g = ga;
          for (std::size_t q = 0; q < g.values.size(); ++q) g.values[q] = (1 - tt) * ga.values[q] + tt * gb.values[q];
          for (auto& poly : iso_contours(g, 0.0, true, gh * gh))
            if (signed_area(poly) > 0) inter[static_cast<std::size_t>(t - 1)].push_back(resample_spacing(poly, b.spacing));
        }
      };
      // One-to-one: cubic Hermite through corresponding points of up to four layers.
      for (std::size_t i = 0; i < layers[k].contours.size(); ++i) {
        const int j = up[k][i];
        if (j < 0) continue;
        const ArcLengthCurve c0(layers[k].contours[i]);
        const ArcLengthCurve c1(layers[k + 1].contours[static_cast<std::size_t>(j)]);
        const ContourCorrespondence& c01 = corr_up[k][i];
        const bool has_prev = k > 0 && down[k][i] >= 0;
        const bool has_next = k + 2 < K && up[k + 1][static_cast<std::size_t>(j)] >= 0;
        std::unique_ptr<ArcLengthCurve> cp, cn;
        const ContourCorrespondence *cprev = nullptr, *cnext = nullptr;
        double sp = 0, sn = 0;
        if (has_prev) {
          const int ip = down[k][i];
          cp = std::make_unique<ArcLengthCurve>(layers[k - 1].contours[static_cast<std::size_t>(ip)]);
          cprev = &corr_up[k - 1][static_cast<std::size_t>(ip)];
          sp = layers[k - 1].position_mm;
        }
        if (has_next) {
          const int jn = up[k + 1][static_cast<std::size_t>(j)];
          cn = std::make_unique<ArcLengthCurve>(layers[k + 2].contours[static_cast<std::size_t>(jn)]);
          cnext = &corr_up[k + 1][static_cast<std::size_t>(j)];
          sn = layers[k + 2].position_mm;
        }
        // A neighbour's point on a plane's cut follows the cut, not the wall:
        // a tangent through it would too, and the chord between the two
        // contours serves instead.
        auto on_cut = [&](std::size_t layer, std::size_t c) -> std::function<bool(const Vector2d&)> {
          const int pl = cut_plane_of[layer][c];
          if (pl < 0) return [](const Vector2d&) { return false; };
          const HalfPlane2 hp = half_plane_on_layer(out.cut_planes[static_cast<std::size_t>(pl)], stack, layers[layer].position_mm);
          const double tol = 2 * params.cut_planes.line_tolerance_mm;
          return [hp, tol](const Vector2d& x) { return std::abs(hp.m.dot(x) - hp.c) <= tol; };
        };
        const auto prev_on_cut = has_prev ? on_cut(k - 1, static_cast<std::size_t>(down[k][i])) : nullptr;
        const auto next_on_cut = has_next ? on_cut(k + 2, static_cast<std::size_t>(up[k + 1][static_cast<std::size_t>(j)])) : nullptr;
        // One sample per correspondence node (the last node closes the turn).
        const std::size_t n = c01.fa.size() - 1;
        std::vector<Vector2d> P0(n), P1(n), M0(n), M1(n);
        for (std::size_t q = 0; q < n; ++q) {
          P0[q] = c0.at(c01.fa[q]);
          P1[q] = c1.at(c01.fb[q]);
          const Vector2d chord = (P1[q] - P0[q]) / h;
          M0[q] = M1[q] = chord;
          if (has_prev) {
            const Vector2d x = cp->at(cprev->a_of_b(c01.fa[q]));
            if (!prev_on_cut(x)) M0[q] = (P1[q] - x) / (s1 - sp);
          }
          if (has_next) {
            const Vector2d x = cn->at(cnext->b_of_a(c01.fb[q]));
            if (!next_on_cut(x)) M1[q] = (x - P0[q]) / (sn - s0);
          }
        }
        // Across a planar cut: the wall clipped by the plane's line at each level.
        {
          // Where the two sides are cut by different planes, the one whose
          // line moves farther across the gap (the shallower) is followed.
          int pl = cut_plane_of[k][i];
          const int pl_up = cut_plane_of[k + 1][static_cast<std::size_t>(j)];
          auto travel = [&](int q) {
            const CutPlane& c = out.cut_planes[static_cast<std::size_t>(q)];
            return std::abs(half_plane_on_layer(c, stack, s1).c - half_plane_on_layer(c, stack, s0).c);
          };
          if (pl < 0 || (pl_up >= 0 && pl_up != pl && travel(pl_up) > travel(pl))) pl = pl_up;
          if (pl >= 0) {
            const CutPlane& cp = out.cut_planes[static_cast<std::size_t>(pl)];
            std::vector<double> ts;
            for (int t = 1; t <= n_int; ++t) ts.push_back(static_cast<double>(t) / (n_int + 1));
            // The drawn contours (on the chord's ends the resampled ones cut
            // the corners by up to a spacing).
            auto drawn = [&](std::size_t layer, std::size_t c) -> const Polygon2& { return layers[layer].drawn()[c]; };
            CutSide lower{drawn(k, i), half_plane_on_layer(cp, stack, s0), {}, 0, false, {}};
            CutSide upper{drawn(k + 1, static_cast<std::size_t>(j)), half_plane_on_layer(cp, stack, s1), {}, 0, false, {}};
            if (has_prev) {
              lower.beyond = drawn(k - 1, static_cast<std::size_t>(down[k][i]));
              lower.beyond_mm = s0 - layers[k - 1].position_mm;
              lower.beyond_half_plane = half_plane_on_layer(cp, stack, layers[k - 1].position_mm);
              lower.beyond_is_cut = cut_plane_of[k - 1][static_cast<std::size_t>(down[k][i])] >= 0;
            }
            if (has_next) {
              upper.beyond = drawn(k + 2, static_cast<std::size_t>(up[k + 1][static_cast<std::size_t>(j)]));
              upper.beyond_mm = layers[k + 2].position_mm - s1;
              upper.beyond_half_plane = half_plane_on_layer(cp, stack, layers[k + 2].position_mm);
              upper.beyond_is_cut = cut_plane_of[k + 2][static_cast<std::size_t>(up[k + 1][static_cast<std::size_t>(j)])] >= 0;
            }
            // Sides reaching beyond a whole plane's line (noisy contours
            // poking through a valve plane) are left to the other rules; the
            // split into the two structures is for partial planes.
            CutPlaneParams cut_params = params.cut_planes;
            cut_params.partial_planes = cut_params.partial_planes && cp.partial;
            const auto cut = plane_cut_interpolate(lower, upper, ts, h, b.spacing, cut_params, corr_params);
            if (cut.size() == ts.size()) {
              for (int t = 1; t <= n_int; ++t)
                for (const auto& poly : cut[static_cast<std::size_t>(t - 1)]) inter[static_cast<std::size_t>(t - 1)].push_back(poly);
              ++out.gaps[k].plane_cut_interpolated;
              continue;
            }
          }
        }
        // The sweep, where a surface is inclined more than atan(sweep_slope)
        // from the long axis between the two slices (a valve plane crossing
        // them): the correspondence moves some point farther than that.
        double displacement = 0;
        for (std::size_t q = 0; q < n; ++q) displacement = std::max(displacement, (P1[q] - P0[q]).norm());
        if (params.sweep_slope > 0 && displacement > params.sweep_slope * h) {
          std::vector<double> ts;
          for (int t = 1; t <= n_int; ++t) ts.push_back(static_cast<double>(t) / (n_int + 1));
          const auto swept = sweep_interpolate({layers[k].contours[i]}, {layers[k + 1].contours[static_cast<std::size_t>(j)]}, ts);
          if (swept.size() == ts.size() && std::none_of(swept.begin(), swept.end(), [](const auto& p) { return p.empty(); })) {
            for (int t = 1; t <= n_int; ++t)
              for (const auto& poly : swept[static_cast<std::size_t>(t - 1)])
                inter[static_cast<std::size_t>(t - 1)].push_back(resample_spacing(poly, b.spacing));
            ++out.gaps[k].sweep_interpolated;
            continue;
          }
        }
        // Every intermediate contour from the correspondence, or none: where
        // one would self-intersect even linearly (a thin crescent shrinking
        // toward the apex, its horns moving), the pair is interpolated by
        // shape instead, so that the gap never goes without layers.
        std::vector<Polygon2> by_correspondence;
        for (int t = 1; t <= n_int; ++t) {
          Polygon2 section = hermite_section(P0, P1, M0, M1, h, static_cast<double>(t) / (n_int + 1), b.spacing);
          if (section.empty()) break;
          by_correspondence.push_back(std::move(section));
        }
        if (static_cast<int>(by_correspondence.size()) == n_int) {
          for (int t = 1; t <= n_int; ++t)
            inter[static_cast<std::size_t>(t - 1)].push_back(std::move(by_correspondence[static_cast<std::size_t>(t - 1)]));
        } else {
          ++out.gaps[k].shape_interpolated;
          const bool slide = std::find(proximity[k].begin(), proximity[k].end(), static_cast<int>(i)) != proximity[k].end();
          shape_based({layers[k].contours[i]}, {layers[k + 1].contours[static_cast<std::size_t>(j)]}, slide);
        }
      }
      // Branching: shape-based interpolation of the signed distance of the union.
      for (const auto& [ia, ib] : branch_groups[k]) {
        std::vector<Polygon2> pa, pb;
        for (int i : ia) pa.push_back(layers[k].contours[static_cast<std::size_t>(i)]);
        for (int j : ib) pb.push_back(layers[k + 1].contours[static_cast<std::size_t>(j)]);
        shape_based(pa, pb, false);
      }
      for (int t = 1; t <= n_int; ++t) {
        auto& polys = inter[static_cast<std::size_t>(t - 1)];
        if (polys.empty()) continue;
        const double s = s0 + h * t / (n_int + 1);
        const int plane = b.add_plane(s, polys, false);
        for (const auto& p : polys) b.add_contour_points(p, s, PointKind::Interpolated, plane);
      }
    }
  }

  // Extrapolation: the base gets a flat cap beyond its slice; the apex (and
  // every branch end) a dome over the contour's medial axis.
  if (params.extrapolate) {
    const std::size_t base_k = out.base_is_first ? 0 : K - 1;
    const int base_dir = out.base_is_first ? -1 : +1;  // direction from the stack toward outside the base
    const double ext = params.base_extension_fraction * out.slice_spacing_mm;
    const double cap_h = params.cap_grid_mm > 0 ? params.cap_grid_mm : b.spacing;
    // With base_cap_plane the cap level is a constraint plane holding the
    // basal contours, so the slab between the basal slice and the cap is
    // constrained like the slab between two slices; left free, the area term
    // cut its rim (4.2 mm off the crescent phantom's basal corner).
    const double s_cap = layers[base_k].position_mm + base_dir * ext;
    const int cap_plane = ext > 0 && params.base_cap_plane ? b.add_plane(s_cap, layers[base_k].contours, false) : -1;
    for (const auto& c : layers[base_k].contours) {
      const double s_base = layers[base_k].position_mm;
      const int rings = static_cast<int>(std::ceil(ext / layer_spacing));
      for (int r = 1; r <= rings; ++r)
        b.add_contour_points(c, s_base + base_dir * ext * r / rings, PointKind::Extrapolated, r == rings ? cap_plane : -1);
      if (ext > 0) {
        Vector2d lo = c[0], hi = c[0];
        bounds_of({c}, lo, hi);
        for (double y = lo.y() + 0.5 * cap_h; y < hi.y(); y += cap_h)
          for (double x = lo.x() + 0.5 * cap_h; x < hi.x(); x += cap_h)
            if (point_in_polygon(Vector2d(x, y), c) && distance_to_boundary(Vector2d(x, y), c) > 0.3 * cap_h)
              b.add_point(Vector2d(x, y), s_base + base_dir * ext, PointKind::Extrapolated, cap_plane);
      }
    }
    // Branch ends: every contour without a one-to-one or branching partner
    // on one side, other than the base layer's side toward the base.
    auto partnered = [&](std::size_t k, std::size_t i, int dir) {
      if (dir > 0) {
        if (k + 1 >= K) return false;
        if (up[k][i] >= 0) return true;
        for (const auto& [ia, ib] : branch_groups[k])
          if (std::find(ia.begin(), ia.end(), static_cast<int>(i)) != ia.end()) return true;
        return false;
      }
      if (k == 0) return false;
      if (down[k][i] >= 0) return true;
      for (const auto& [ia, ib] : branch_groups[k - 1])
        if (std::find(ib.begin(), ib.end(), static_cast<int>(i)) != ib.end()) return true;
      return false;
    };
    const std::size_t apex_k = out.base_is_first ? K - 1 : 0;
    const int apex_dir = -base_dir;
    for (std::size_t k = 0; k < K; ++k) {
      for (std::size_t i = 0; i < layers[k].contours.size(); ++i) {
        for (int dir : {-1, +1}) {
          if (partnered(k, i, dir)) continue;
          if (k == base_k && dir == base_dir) continue;  // the base cap handles it
          const Polygon2& contour = layers[k].contours[i];
          const double s0 = layers[k].position_mm;
          const auto axis = medial_axis(contour, 0.5);
          const MedialPoint pole = medial_pole(axis);
          double d = 0.5 * out.slice_spacing_mm;
          const bool is_apex = k == apex_k && dir == apex_dir;
          if (!is_apex) {
            // Another branch end: a dome of half a slice spacing over it.
            b.add_dome(contour, s0, dir, d);
            b.add_point(pole.point, s0 + dir * d, PointKind::Extrapolated, -1);
            continue;
          }
          // Apex height from the shrinking areas of the chain toward the apex.
          std::vector<std::pair<double, double>> sa{{s0, signed_area(contour)}};
          std::size_t kk = k, ii = i;
          for (int step = 0; step < 2; ++step) {
            const int prev = dir > 0 ? down[kk][ii] : (kk + 1 < K ? up[kk][ii] : -1);
            if (prev < 0 || (dir > 0 && kk == 0)) break;
            kk = dir > 0 ? kk - 1 : kk + 1;
            ii = static_cast<std::size_t>(prev);
            sa.emplace_back(layers[kk].position_mm, signed_area(layers[kk].contours[ii]));
          }
          if (sa.size() >= 2 && sa[1].second > sa[0].second) {
            // Distance beyond s0 where the area reaches zero: quadratic through
            // three layers when it has a root in range, else linear.
            const double dist1 = std::abs(sa[1].first - sa[0].first);
            double est = sa[0].second * dist1 / (sa[1].second - sa[0].second);
            if (sa.size() == 3) {
              const double x0 = 0, x1 = -dist1, x2 = -std::abs(sa[2].first - sa[0].first);
              const double y0 = sa[0].second, y1 = sa[1].second, y2 = sa[2].second;
              // Lagrange quadratic A(x), x measured outward from s0.
              const double a = y0 / ((x0 - x1) * (x0 - x2)) + y1 / ((x1 - x0) * (x1 - x2)) + y2 / ((x2 - x0) * (x2 - x1));
              const double bq = -y0 * (x1 + x2) / ((x0 - x1) * (x0 - x2)) - y1 * (x0 + x2) / ((x1 - x0) * (x1 - x2)) -
                                y2 * (x0 + x1) / ((x2 - x0) * (x2 - x1));
              const double c = y0;
              const double disc = bq * bq - 4 * a * c;
              if (std::abs(a) > 1e-12 && disc >= 0) {
                const double r1 = (-bq - std::sqrt(disc)) / (2 * a), r2 = (-bq + std::sqrt(disc)) / (2 * a);
                double root = 1e300;
                for (double r : {r1, r2})
                  if (r > 0 && r < root) root = r;
                if (root < 1e300) est = root;
              }
            }
            d = est;
          }
          d = std::clamp(d, params.apex_min_fraction * out.slice_spacing_mm, params.apex_max_fraction * out.slice_spacing_mm);
          // The apex lies over the point where the medial axis' thin ends
          // converge (medial_tip_centre): the gap between a crescent's horns.
          // The pole, the thickest point, sits in the middle of a crescent's
          // arc, up to 7 mm off on the phantoms. A round contour's thin ends
          // are boundary noise, so its apex stays over the pole: the weight
          // of the tip centre grows from 0 at elongation 2 to 1 at 4 (noisy
          // circles reach 2.2 on the phantoms, apical crescents 7.5 to 10.7).
          const double w = std::clamp((medial_elongation(axis) - 2.0) / 2.0, 0.0, 1.0);
          const Vector2d tip = pole.point + w * (medial_tip_centre(axis, params.apex_tip_fraction) - pole.point);
          out.has_apex = true;
          out.apex = stack.to_patient(tip, s0 + dir * d);
          for (const auto& m : axis) out.apex_medial_axis.push_back(stack.to_patient(m.point, s0));
          out.apex_foot = stack.to_patient(pole.point, s0);
          b.add_dome(contour, s0, dir, d, tip - pole.point);
          b.add_point(tip, s0 + dir * d, PointKind::Extrapolated, -1);
        }
      }
    }
  }
  for (std::size_t i = 0; i < out.points.size(); ++i)
    if (!out.points[i].allFinite())
      throw AlgorithmError("group " + stack.group + ": dense point " + std::to_string(i) + " (" +
                           (out.kinds[i] == PointKind::Measured       ? "measured"
                            : out.kinds[i] == PointKind::Interpolated ? "interpolated"
                                                                      : "extrapolated") +
                           ") is not finite");
  return out;
}

}  // namespace rvbench::recon
