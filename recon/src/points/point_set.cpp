#include "points/point_set.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>

#include "points/correspondence.h"
#include "points/cut_planes.h"
#include "points/long_axis_extension.h"
#include "points/medial_axis.h"
#include "points/sweep_interpolation.h"
#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"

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

std::vector<double> fractions(int n_int) {
  std::vector<double> ts;
  for (int t = 1; t <= n_int; ++t) ts.push_back(static_cast<double>(t) / (n_int + 1));
  return ts;
}

// Endpoints and tangents of the cubic Hermite curves between two matched
// contours, one per correspondence node (the last node closes the turn).
struct HermiteEnds {
  std::vector<Vector2d> P0, P1, M0, M1;
};

// The steps of build_point_set, sharing the stack, the matching of
// neighbouring layers and the output.
class PointSetBuilder {
 public:
  PointSetBuilder(const ContourStack& stack, const PointSetParams& params)
      : stack_(stack), params_(params), layers_(stack.layers), K_(stack.layers.size()) {
    corr_params_.method = params.correspondence;
    corr_params_.normal_weight = params.normal_weight;
    out_.group = stack.group;
    out_.origin = stack.origin;
    out_.u = stack.u;
    out_.v = stack.v;
    out_.normal = stack.normal;
    // In-plane spacing from the resampled contours.
    double len = 0;
    std::size_t count = 0;
    for (const auto& l : layers_)
      for (const auto& c : l.contours) {
        len += perimeter(c);
        count += c.size();
      }
    spacing_ = len / static_cast<double>(count);
    std::vector<double> gaps;
    for (std::size_t k = 1; k < K_; ++k)
      gaps.push_back(layers_[k].position_mm - layers_[k - 1].position_mm);
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    out_.slice_spacing_mm = gaps[gaps.size() / 2];
    layer_spacing_ = params.layer_spacing_mm > 0 ? params.layer_spacing_mm : spacing_;
    out_.base_is_first = base_is_first();
  }

  DensePointSet run() {
    add_measured_layers();
    match_layers();
    if (params_.interpolate) {
      assign_cut_planes();
      for (std::size_t k = 0; k + 1 < K_; ++k) interpolate_gap(k);
    }
    if (params_.extrapolate) {
      add_base_cap();
      add_branch_ends_and_apex();
    }
    add_long_axis();
    check_finite();
    return std::move(out_);
  }

 private:
  // ---- output ---------------------------------------------------------------

  void add_point(const Vector2d& w, double s, PointKind kind, int plane) {
    out_.points.push_back(stack_.to_patient(w, s));
    out_.kinds.push_back(kind);
    out_.plane_of_point.push_back(plane);
  }
  int add_plane(double s, std::vector<Polygon2> contours, bool measured) {
    out_.planes.push_back({s, std::move(contours), measured});
    return static_cast<int>(out_.planes.size()) - 1;
  }
  void add_contour_points(const Polygon2& p, double s, PointKind kind, int plane) {
    for (const auto& q : p) add_point(q, s, kind, plane);
  }

  // With PointSetParams::long_axis_ends, the stack beyond layer k in
  // direction dir from the long-axis contours (recon/src/points/long_axis_extension.h):
  // each level a synthetic constraint plane with its contour points, the
  // last one's inside covered by a grid of points like the base cap.
  // Returns false (nothing added) where the rule does not apply.
  bool add_long_axis_extension(std::size_t k, int dir,
                               double max_height_mm = std::numeric_limits<double>::infinity()) {
    if (!params_.long_axis_ends) return false;
    LongAxisExtensionParams ep;
    ep.max_height_mm = max_height_mm;
    ep.step_mm = layer_spacing_;
    ep.resample_spacing_mm = spacing_;
    double disagreement = 0;
    const auto levels = long_axis_extension(stack_, k, dir, ep, &disagreement);
    if (disagreement > ep.max_end_disagreement_mm)
      out_.long_axis_end_disagreements.push_back({layers_[k].slice_id, disagreement});
    if (levels.empty()) return false;
    for (const auto& level : levels) {
      const int plane = add_plane(level.position_mm, level.contours, false);
      for (const auto& c : level.contours)
        add_contour_points(c, level.position_mm, PointKind::Extrapolated, plane);
    }
    const int top_plane = static_cast<int>(out_.planes.size()) - 1;
    for (const auto& c : levels.back().contours)
      add_cap_grid(c, levels.back().position_mm, top_plane);
    return true;
  }

  // A cap's inner points: a grid over contour c at position s (spacing
  // PointSetParams::cap_grid_mm, else the resampling spacing), keeping the
  // nodes inside it farther than 0.3 grid steps from its boundary (the
  // contour's own points cover the rim).
  void add_cap_grid(const Polygon2& c, double s, int plane) {
    const double h = params_.cap_grid_mm > 0 ? params_.cap_grid_mm : spacing_;
    Vector2d lo = c[0], hi = c[0];
    bounds_of({c}, lo, hi);
    for (double y = lo.y() + 0.5 * h; y < hi.y(); y += h)
      for (double x = lo.x() + 0.5 * h; x < hi.x(); x += h)
        if (point_in_polygon(Vector2d(x, y), c) &&
            distance_to_boundary(Vector2d(x, y), c) > 0.3 * h)
          add_point(Vector2d(x, y), s, PointKind::Extrapolated, plane);
  }

  // The long-axis sections' points, after every short-axis one (of two
  // points that the cut domain merges, the earlier is kept).
  void add_long_axis() {
    out_.long_axis = stack_.long_axis;
    for (const auto& sec : out_.long_axis) {
      for (const auto& p : sec.drawn_points) {
        out_.points.push_back(p);
        out_.kinds.push_back(PointKind::Measured);
        out_.plane_of_point.push_back(kLongAxisPointPlane);
      }
      for (const auto& p : sec.chord_points) {
        out_.points.push_back(p);
        out_.kinds.push_back(PointKind::Extrapolated);
        out_.plane_of_point.push_back(kLongAxisPointPlane);
      }
    }
  }

  // ---- base end and measured layers -----------------------------------------

  bool base_is_first() const {
    if (params_.base_end == BaseEnd::First) return true;
    if (params_.base_end == BaseEnd::Last) return false;
    auto layer_area = [&](std::size_t k) {
      double a = 0;
      for (const auto& c : layers_[k].contours) a += signed_area(c);
      return a;
    };
    const std::size_t K = K_;
    return layer_area(0) + (K > 2 ? layer_area(1) : 0) >=
           layer_area(K - 1) + (K > 2 ? layer_area(K - 2) : 0);
  }

  // Measured layers keep the drawn vertices (exactly on the contour);
  // resampled copies drive matching and interpolation.
  void add_measured_layers() {
    for (std::size_t k = 0; k < K_; ++k) {
      const auto& drawn = layers_[k].drawn();
      const int plane = add_plane(layers_[k].position_mm, drawn, true);
      for (const auto& c : drawn)
        add_contour_points(c, layers_[k].position_mm, PointKind::Measured, plane);
    }
  }

  // ---- matching ----------------------------------------------------------------

  double gap_of(std::size_t k) const { return layers_[k + 1].position_mm - layers_[k].position_mm; }

  // Per gap: the overlap graph's components (one-to-one pairs and branchings),
  // then proximity pairs among the contours that overlap nothing.
  void match_layers() {
    up_.resize(K_);
    down_.resize(K_);
    corr_up_.resize(K_);
    proximity_.resize(K_);
    branch_groups_.resize(K_);
    for (std::size_t k = 0; k < K_; ++k) {
      up_[k].assign(layers_[k].contours.size(), -1);
      down_[k].assign(layers_[k].contours.size(), -1);
      corr_up_[k].resize(layers_[k].contours.size());
    }
    for (std::size_t k = 0; k + 1 < K_; ++k) out_.gaps.push_back(match_gap(k));
  }

  void pair(std::size_t k, std::size_t i, int j) {
    up_[k][i] = j;
    down_[k + 1][static_cast<std::size_t>(j)] = static_cast<int>(i);
    corr_up_[k][i] = correspond_contours(layers_[k].contours[i],
                                         layers_[k + 1].contours[static_cast<std::size_t>(j)],
                                         gap_of(k), corr_params_);
  }

  GapMatch match_gap(std::size_t k) {
    const auto& A = layers_[k].contours;
    const auto& B = layers_[k + 1].contours;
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
      for (int x : members)
        (x < static_cast<int>(na) ? ia : ib)
            .push_back(x < static_cast<int>(na) ? x : x - static_cast<int>(na));
      if (ia.size() == 1 && ib.size() == 1) {
        pair(k, static_cast<std::size_t>(ia[0]), ib[0]);
        ++gm.pairs;
      } else if (!ia.empty() && !ib.empty()) {
        branch_groups_[k].push_back({ia, ib});
        ++gm.branchings;
      }
    }
    // Proximity pairs among the contours that overlap nothing across the gap.
    const double reach =
        params_.proximity_match_fraction * (layers_[k + 1].position_mm - layers_[k].position_mm);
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
      pair(k, i, j);
      proximity_[k].push_back(static_cast<int>(i));
      ++gm.pairs;
      ++gm.proximity_pairs;
    }
    for (std::size_t i = 0; i < na; ++i) gm.ends += lonely(i) && up_[k][i] < 0;
    for (std::size_t j = 0; j < nb; ++j) gm.ends += lonely(na + j) && down_[k + 1][j] < 0;
    return gm;
  }

  // ---- planar cuts -----------------------------------------------------------

  // The plane holding a chord of each measured contour, or -1. Valve planes
  // and the outflow tract's end are at the base: a plane held by chords in
  // the apical half (straight joins of small apical contours) is not used.
  // Every contour that reaches a plane's line is cut by it, whether or not
  // its chord there is long enough to have found the plane; one that lies
  // wholly beyond a partial plane's line (the second structure, above the
  // first's valve plane) is not, and a partial plane cuts only the contours
  // with a chord on it. Where several planes cut a contour, the one with a
  // chord on it comes first.
  void assign_cut_planes() {
    out_.cut_planes = detect_cut_planes(stack_, params_.cut_planes);
    std::erase_if(out_.cut_planes, [&](const CutPlane& cp) {
      return std::any_of(cp.chords.begin(), cp.chords.end(), [&](const Chord& ch) {
        const auto from_base = static_cast<std::size_t>(
            out_.base_is_first ? ch.layer : static_cast<int>(K_) - 1 - ch.layer);
        return 2 * from_base >= K_;
      });
    });
    cut_plane_of_.resize(K_);
    for (std::size_t k = 0; k < K_; ++k) cut_plane_of_[k].assign(layers_[k].contours.size(), -1);
    const double tol = 2 * params_.cut_planes.line_tolerance_mm;
    for (int pass = 0; pass < 2; ++pass)
      for (std::size_t pl = 0; pl < out_.cut_planes.size(); ++pl)
        for (std::size_t k = 0; k < K_; ++k) {
          const CutPlane& cp = out_.cut_planes[pl];
          const HalfPlane2 hp = half_plane_on_layer(cp, stack_, layers_[k].position_mm);
          for (std::size_t i = 0; i < layers_[k].contours.size(); ++i) {
            int& slot = cut_plane_of_[k][i];
            if (slot >= 0) continue;
            const bool chorded =
                std::any_of(cp.chords.begin(), cp.chords.end(), [&](const Chord& ch) {
                  return ch.layer == static_cast<int>(k) && ch.contour == static_cast<int>(i);
                });
            // A partial plane's line crosses the other structure wherever it
            // runs: only contours with a chord on it are cut.
            if ((pass == 0 || cp.partial) && !chorded) continue;
            const Polygon2& c = layers_[k].contours[i];
            if (reach_beyond(c, hp) > -tol && reach_beyond(c, HalfPlane2{-hp.m, -hp.c}) > -tol)
              slot = static_cast<int>(pl);
          }
        }
  }

  // ---- interpolation -------------------------------------------------------------

  // The intermediate layers of gap k: every one-to-one pair, then every
  // branching, then one constraint plane per level that holds a contour.
  void interpolate_gap(std::size_t k) {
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

  using Levels = std::vector<std::vector<Polygon2>>;  // per intermediate level, its contours

  // Shape-based interpolation: the zero level of the blended signed
  // distances of the two sides (Herman et al. 1992). For regions that do
  // not overlap (proximity pairs), each side is first moved by its share of
  // the offset between the area centroids, so the blend slides from one to
  // the other instead of vanishing between them.
  void shape_based(const std::vector<Polygon2>& pa, const std::vector<Polygon2>& pb, bool slide,
                   int n_int, Levels& inter) const {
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

  // A neighbour's point on a plane's cut follows the cut, not the wall: a
  // tangent through it would too, and the chord between the two contours
  // serves instead.
  std::function<bool(const Vector2d&)> on_cut(std::size_t layer, std::size_t c) const {
    const int pl = cut_plane_of_[layer][c];
    if (pl < 0) return [](const Vector2d&) { return false; };
    const HalfPlane2 hp = half_plane_on_layer(out_.cut_planes[static_cast<std::size_t>(pl)], stack_,
                                              layers_[layer].position_mm);
    const double tol = 2 * params_.cut_planes.line_tolerance_mm;
    return [hp, tol](const Vector2d& x) { return std::abs(hp.m.dot(x) - hp.c) <= tol; };
  }

  // Cubic Hermite through corresponding points of up to four layers: the
  // tangents come from the neighbours beyond the gap where they are matched.
  HermiteEnds hermite_ends(std::size_t k, std::size_t i, std::size_t j) const {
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

  // One one-to-one pair, by the first rule that gives every level: across a
  // planar cut, by the sweep, along the correspondence, else by shape.
  void interpolate_pair(std::size_t k, std::size_t i, std::size_t j, int n_int, Levels& inter) {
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
      Polygon2 section = hermite_section(e.P0, e.P1, e.M0, e.M1, h,
                                         static_cast<double>(t) / (n_int + 1), spacing_);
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

  // Across a planar cut: the wall clipped by the plane's line at each level.
  // Where the two sides are cut by different planes, the one whose line
  // moves farther across the gap (the shallower) is followed.
  bool interpolate_across_cut(std::size_t k, std::size_t i, std::size_t j, int n_int,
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

  // The sweep, where a surface is inclined more than atan(sweep_slope) from
  // the long axis between the two slices (a valve plane crossing them): the
  // correspondence moves some point farther than that.
  bool sweep(std::size_t k, std::size_t i, std::size_t j, const HermiteEnds& e, int n_int,
             Levels& inter) {
    const double h = gap_of(k);
    double displacement = 0;
    for (std::size_t q = 0; q < e.P0.size(); ++q)
      displacement = std::max(displacement, (e.P1[q] - e.P0[q]).norm());
    if (!(params_.sweep_slope > 0 && displacement > params_.sweep_slope * h)) return false;
    const std::vector<double> ts = fractions(n_int);
    const auto swept =
        sweep_interpolate({layers_[k].contours[i]}, {layers_[k + 1].contours[j]}, ts);
    if (swept.size() != ts.size() ||
        std::any_of(swept.begin(), swept.end(), [](const auto& p) { return p.empty(); }))
      return false;
    for (int t = 1; t <= n_int; ++t)
      for (const auto& poly : swept[static_cast<std::size_t>(t - 1)])
        inter[static_cast<std::size_t>(t - 1)].push_back(resample_spacing(poly, spacing_));
    ++out_.gaps[k].sweep_interpolated;
    return true;
  }

  // ---- extrapolation ---------------------------------------------------------------

  std::size_t base_layer() const { return out_.base_is_first ? 0 : K_ - 1; }
  int base_dir() const {
    return out_.base_is_first ? -1 : +1;
  }  // from the stack toward outside the base

  // The base: a flat cap base_extension_fraction of a slice spacing beyond
  // its slice. With base_cap_plane the cap level is a constraint plane
  // holding the basal contours, so the slab between the basal slice and the
  // cap is constrained like the slab between two slices; left free, the
  // area term cuts its rim.
  void add_base_cap() {
    const std::size_t base_k = base_layer();
    const int dir = base_dir();
    double ext = params_.base_extension_fraction * out_.slice_spacing_mm;
    // Valve points bound the base: no farther than the farthest of them
    // beyond the basal slice; a flat cap stands at their mean.
    double bound = std::numeric_limits<double>::infinity();
    if (params_.long_axis_ends && !stack_.base_landmarks.empty()) {
      double sum = 0, far = -std::numeric_limits<double>::infinity();
      for (const auto& l : stack_.base_landmarks) {
        const double r =
            dir * (stack_.normal.dot(l.point - stack_.origin) - layers_[base_k].position_mm);
        sum += std::max(r, 0.0);
        far = std::max(far, r);
      }
      if (far > 0) {
        bound = far;
        ext = sum / static_cast<double>(stack_.base_landmarks.size());
        out_.base_landmarks = static_cast<int>(stack_.base_landmarks.size());
      } else {
        // Every valve point at or inside the basal slice: the short-axis
        // contours reach past the valve, and they are kept.
        out_.base_landmarks_inside_mm = -far;
      }
    }
    // Long-axis contours that reach beyond the basal slice give the base.
    if (add_long_axis_extension(base_k, dir, bound)) {
      out_.base_from_long_axis = true;
      return;
    }
    const double s_cap = layers_[base_k].position_mm + dir * ext;
    const int cap_plane =
        ext > 0 && params_.base_cap_plane ? add_plane(s_cap, layers_[base_k].contours, false) : -1;
    for (const auto& c : layers_[base_k].contours) {
      const double s_base = layers_[base_k].position_mm;
      const int rings = static_cast<int>(std::ceil(ext / layer_spacing_));
      for (int r = 1; r <= rings; ++r)
        add_contour_points(c, s_base + dir * ext * r / rings, PointKind::Extrapolated,
                           r == rings ? cap_plane : -1);
      if (ext > 0) add_cap_grid(c, s_base + dir * ext, cap_plane);
    }
  }

  // A contour has a one-to-one or branching partner on side `dir`.
  bool partnered(std::size_t k, std::size_t i, int dir) const {
    if (dir > 0) {
      if (k + 1 >= K_) return false;
      if (up_[k][i] >= 0) return true;
      for (const auto& [ia, ib] : branch_groups_[k])
        if (std::find(ia.begin(), ia.end(), static_cast<int>(i)) != ia.end()) return true;
      return false;
    }
    if (k == 0) return false;
    if (down_[k][i] >= 0) return true;
    for (const auto& [ia, ib] : branch_groups_[k - 1])
      if (std::find(ib.begin(), ib.end(), static_cast<int>(i)) != ib.end()) return true;
    return false;
  }

  // Branch ends: every contour without a partner on one side, other than
  // the base layer's side toward the base, gets a dome over its medial axis;
  // the apical end's dome is the apex.
  void add_branch_ends_and_apex() {
    const std::size_t apex_k = out_.base_is_first ? K_ - 1 : 0;
    const int apex_dir = -base_dir();
    // Long-axis contours beyond the apical slice give the apex.
    const bool apex_by_long_axis = add_long_axis_extension(apex_k, apex_dir);
    out_.apex_from_long_axis = apex_by_long_axis;
    for (std::size_t k = 0; k < K_; ++k)
      for (std::size_t i = 0; i < layers_[k].contours.size(); ++i)
        for (int dir : {-1, +1}) {
          if (partnered(k, i, dir)) continue;
          if (k == base_layer() && dir == base_dir()) continue;  // the base cap handles it
          const Polygon2& contour = layers_[k].contours[i];
          const double s0 = layers_[k].position_mm;
          const auto axis = medial_axis(contour, 0.5);
          const MedialPoint pole = medial_pole(axis);
          if (k == apex_k && dir == apex_dir) {
            if (!apex_by_long_axis) add_apex(k, i, dir, axis, pole);
            continue;
          }
          // Another branch end: a dome of half a slice spacing over it.
          const double d = 0.5 * out_.slice_spacing_mm;
          add_dome(contour, s0, dir, d);
          add_point(pole.point, s0 + dir * d, PointKind::Extrapolated, -1);
        }
  }

  // Apex height from the shrinking areas of the chain toward the apex: the
  // distance beyond the apical slice where the area reaches zero, quadratic
  // through three layers when it has a root in range, else linear; half a
  // slice spacing when the areas do not shrink.
  double apex_height(std::size_t k, std::size_t i, int dir) const {
    double d = 0.5 * out_.slice_spacing_mm;
    const double s0 = layers_[k].position_mm;
    std::vector<std::pair<double, double>> sa{{s0, signed_area(layers_[k].contours[i])}};
    std::size_t kk = k, ii = i;
    for (int step = 0; step < 2; ++step) {
      const int prev = dir > 0 ? down_[kk][ii] : (kk + 1 < K_ ? up_[kk][ii] : -1);
      if (prev < 0 || (dir > 0 && kk == 0)) break;
      kk = dir > 0 ? kk - 1 : kk + 1;
      ii = static_cast<std::size_t>(prev);
      sa.emplace_back(layers_[kk].position_mm, signed_area(layers_[kk].contours[ii]));
    }
    if (sa.size() >= 2 && sa[1].second > sa[0].second) {
      const double dist1 = std::abs(sa[1].first - sa[0].first);
      double est = sa[0].second * dist1 / (sa[1].second - sa[0].second);
      if (sa.size() == 3) {
        const double x0 = 0, x1 = -dist1, x2 = -std::abs(sa[2].first - sa[0].first);
        const double y0 = sa[0].second, y1 = sa[1].second, y2 = sa[2].second;
        // Lagrange quadratic A(x), x measured outward from s0.
        const double a = y0 / ((x0 - x1) * (x0 - x2)) + y1 / ((x1 - x0) * (x1 - x2)) +
                         y2 / ((x2 - x0) * (x2 - x1));
        const double bq = -y0 * (x1 + x2) / ((x0 - x1) * (x0 - x2)) -
                          y1 * (x0 + x2) / ((x1 - x0) * (x1 - x2)) -
                          y2 * (x0 + x1) / ((x2 - x0) * (x2 - x1));
        const double c = y0;
        const double disc = bq * bq - 4 * a * c;
        if (std::abs(a) > 1e-12 && disc >= 0) {
          const double r1 = (-bq - std::sqrt(disc)) / (2 * a),
                       r2 = (-bq + std::sqrt(disc)) / (2 * a);
          double root = 1e300;
          for (double r : {r1, r2})
            if (r > 0 && r < root) root = r;
          if (root < 1e300) est = root;
        }
      }
      d = est;
    }
    return std::clamp(d, params_.apex_min_fraction * out_.slice_spacing_mm,
                      params_.apex_max_fraction * out_.slice_spacing_mm);
  }

  // The apex lies over the point where the medial axis' thin ends converge
  // (medial_tip_centre): the gap between a crescent's horns. The pole, the
  // thickest point, sits in the middle of a crescent's arc. A round
  // contour's thin ends are boundary noise, so its apex stays over the
  // pole: the weight of the tip centre grows from 0 at elongation 2 to 1 at
  // 4 (noisy circles reach about 2.2, apical crescents 7.5 and more).
  void add_apex(std::size_t k, std::size_t i, int dir, const std::vector<MedialPoint>& axis,
                const MedialPoint& pole) {
    const Polygon2& contour = layers_[k].contours[i];
    const double s0 = layers_[k].position_mm;
    const double d = apex_height(k, i, dir);
    const double w = std::clamp((medial_elongation(axis) - 2.0) / 2.0, 0.0, 1.0);
    const Vector2d tip =
        pole.point + w * (medial_tip_centre(axis, params_.apex_tip_fraction) - pole.point);

    out_.has_apex = true;
    out_.apex = stack_.to_patient(tip, s0 + dir * d);
    for (const auto& m : axis) out_.apex_medial_axis.push_back(stack_.to_patient(m.point, s0));
    out_.apex_foot = stack_.to_patient(pole.point, s0);
    add_dome(contour, s0, dir, d, tip - pole.point);
    add_point(tip, s0 + dir * d, PointKind::Extrapolated, -1);
  }

  // Dome over `contour` (at position s0) toward direction dir (+1/-1), height
  // d. Height over w: d * (delta/delta_max) * (2 - delta/delta_max), delta
  // the distance to the boundary (its ridge is the medial axis): a
  // paraboloid over the medial axis, exact for a paraboloidal apex. Every
  // point also shifts by `lean` times its share of the height, so the dome
  // leans and its top stands `lean` away (the apex's offset from the pole).
  void add_dome(const Polygon2& contour, double s0, int dir, double d,
                const Vector2d& lean = Vector2d::Zero()) {
    const double h = params_.cap_grid_mm > 0 ? params_.cap_grid_mm : spacing_;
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

  void check_finite() const {
    for (std::size_t i = 0; i < out_.points.size(); ++i)
      if (!out_.points[i].allFinite())
        throw AlgorithmError("group " + stack_.group + ": dense point " + std::to_string(i) + " (" +
                             (out_.kinds[i] == PointKind::Measured       ? "measured"
                              : out_.kinds[i] == PointKind::Interpolated ? "interpolated"
                                                                         : "extrapolated") +
                             ") is not finite");
  }

  const ContourStack& stack_;
  const PointSetParams& params_;
  const std::vector<StackLayer>& layers_;
  const std::size_t K_;
  CorrespondenceParams corr_params_;
  DensePointSet out_;
  double spacing_ = 1.5;  // in-plane resampling spacing
  double layer_spacing_ = 1.5;
  // Matching: up_[k][i] the one-to-one partner in layer k + 1 of contour i
  // of layer k (-1: none), down_ the reverse; the correspondence of each
  // pair by its lower contour; proximity pairs' lower contours, and
  // branchings (contours of layer k, of layer k + 1), per gap.
  std::vector<std::vector<int>> up_, down_;
  std::vector<std::vector<ContourCorrespondence>> corr_up_;
  std::vector<std::vector<int>> proximity_;
  std::vector<std::vector<std::pair<std::vector<int>, std::vector<int>>>> branch_groups_;
  std::vector<std::vector<int>> cut_plane_of_;  // per layer and contour: the planar cut, -1 none
};

}  // namespace

DensePointSet build_point_set(const ContourStack& stack, const PointSetParams& params) {
  if (stack.layers.size() < 2)
    throw InvalidInputError(
        "group " + stack.group + ": " + std::to_string(stack.layers.size()) +
        " contoured slice(s); at least two parallel slices are needed for a 3D reconstruction");
  validate(params);
  return PointSetBuilder(stack, params).run();
}

PointSetStats point_set_stats(const ContourStack& stack, const DensePointSet& points) {
  PointSetStats s;
  s.layers = static_cast<int>(stack.layers.size());
  s.points = static_cast<int>(points.points.size());
  s.cut_planes = static_cast<int>(points.cut_planes.size());
  for (const auto& gap : points.gaps) s.plane_cut_gaps += gap.plane_cut_interpolated;
  s.long_axis_sections = static_cast<int>(points.long_axis.size());
  s.base_from_long_axis = points.base_from_long_axis;
  s.apex_from_long_axis = points.apex_from_long_axis;
  s.base_landmarks = points.base_landmarks;
  s.has_apex = points.has_apex;
  return s;
}

}  // namespace rvbench::recon
