#include "points/cut_planes.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <tuple>

#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool finite_positive(double x) { return std::isfinite(x) && x > 0; }

// Distance of p from the line through a and b (a != b).
double line_distance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d d = b - a;
  return std::abs(cross2(d, p - a)) / d.norm();
}

// Least-squares plane through points: unit normal and the largest residual.
std::pair<Vector3d, double> fit_plane(const std::vector<Vector3d>& x, Vector3d& centroid) {
  centroid = Vector3d::Zero();
  for (const auto& p : x) centroid += p;
  centroid /= static_cast<double>(x.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : x) cov += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Vector3d n = eig.eigenvectors().col(0).normalized();  // smallest eigenvalue first
  double worst = 0;
  for (const auto& p : x) worst = std::max(worst, std::abs(n.dot(p - centroid)));
  return {n, worst};
}

}  // namespace

// The boundary walked inside the half-plane, and along the line from each
// exit to the entry that closes its interval (crossings sorted along the
// line; for a simple polygon consecutive pairs bound the intervals inside it).
std::vector<Polygon2> clip_to_half_plane(const Polygon2& poly, const HalfPlane2& h) {
  if (poly.size() < 3)
    throw InvalidInputError("clip_to_half_plane: a polygon needs at least 3 vertices");
  const std::size_t n = poly.size();
  std::vector<double> f(n);
  bool any_in = false, any_out = false;
  for (std::size_t i = 0; i < n; ++i) {
    f[i] = h.m.dot(poly[i]) - h.c;
    (f[i] <= 0 ? any_in : any_out) = true;
  }
  if (!any_out) return {poly};
  if (!any_in) return {};
  struct Crossing {
    Vector2d x;
    std::size_t edge;  // from vertex edge to edge + 1
    bool entry;        // outside -> inside
    double s;          // position along the line
  };
  const Vector2d d(-h.m.y(), h.m.x());  // travel along the line with the region on the left
  std::vector<Crossing> cr;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const bool in_i = f[i] <= 0, in_j = f[j] <= 0;
    if (in_i == in_j) continue;
    const double t = f[i] / (f[i] - f[j]);
    const Vector2d x = poly[i] + t * (poly[j] - poly[i]);
    cr.push_back({x, i, in_j, d.dot(x)});
  }
  std::vector<std::size_t> order(cr.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return cr[a].s != cr[b].s ? cr[a].s < cr[b].s : a < b;
  });
  std::vector<std::size_t> rank(cr.size()), partner(cr.size());
  for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = k;
  for (std::size_t k = 0; k < cr.size(); ++k) partner[k] = order[rank[k] ^ 1u];
  // Crossings in polygon order: edge index order, so the next crossing
  // after an entry on edge e is the next in `cr` (cyclically).
  std::vector<bool> used(cr.size(), false);
  std::vector<Polygon2> out;
  for (std::size_t start = 0; start < cr.size(); ++start) {
    if (!cr[start].entry || used[start]) continue;
    Polygon2 loop;
    std::size_t k = start;
    for (std::size_t guard = 0; guard <= cr.size(); ++guard) {
      used[k] = true;
      loop.push_back(cr[k].x);
      // Walk from the entry to the next crossing (an exit).
      const std::size_t exit = (k + 1) % cr.size();
      if (cr[exit].entry) return {};  // not a simple polygon
      for (std::size_t v = (cr[k].edge + 1) % n;; v = (v + 1) % n) {
        loop.push_back(poly[v]);
        if (v == cr[exit].edge) break;
      }
      used[exit] = true;
      loop.push_back(cr[exit].x);
      k = partner[exit];
      if (!cr[k].entry) return {};
      if (k == start) break;
    }
    if (k != start) return {};
    out.push_back(remove_duplicate_points(loop, 1e-9));
  }
  return out;
}

double reach_beyond(const Polygon2& polygon, const HalfPlane2& h) {
  double reach = -std::numeric_limits<double>::infinity();
  for (const auto& q : polygon) reach = std::max(reach, h.m.dot(q) - h.c);
  return reach;
}

namespace {

enum class RunSupport { Whole, EndsOnly };

// Straight runs of the polygon, longest first, disjoint. Whole: the whole
// polygon lies on the left of each run. EndsOnly: the runs the whole polygon
// does not lie behind, but with an end that turns to the left (the region's
// side), as the boundary does where a wall meets a cutting plane; other
// parts may cross the line (a second structure joined to the cut one). A
// notch's floor turns right at both ends and is neither.
std::vector<std::pair<int, int>> runs_of(const Polygon2& polygon, double tolerance_mm,
                                         double min_length_mm, RunSupport mode) {
  if (polygon.size() < 3)
    throw InvalidInputError("straight_runs: a polygon needs at least 3 vertices");
  if (!finite_positive(tolerance_mm) || !finite_positive(min_length_mm))
    throw InvalidInputError("straight_runs: tolerance and length must be finite and > 0");
  const int n = static_cast<int>(polygon.size());
  auto at = [&](int i) -> const Vector2d& {
    return polygon[static_cast<std::size_t>(((i % n) + n) % n)];
  };
  // Longest run from each start: extended while every vertex in between
  // stays within the tolerance of the line through its ends.
  struct Run {
    int start, count;  // vertices start .. start + count (cyclic)
    double length;
  };
  std::vector<Run> runs;
  for (int i = 0; i < n; ++i) {
    int best = 0;
    for (int k = 2; k < n - 1; ++k) {
      const Vector2d &a = at(i), &b = at(i + k);
      if ((b - a).norm() <= 0) break;
      bool ok = true;
      for (int q = 1; q < k && ok; ++q) ok = line_distance(at(i + q), a, b) <= tolerance_mm;
      if (!ok) break;
      best = k;
    }
    if (best == 0) continue;
    const double length = (at(i + best) - at(i)).norm();
    if (length < min_length_mm) continue;
    // The whole polygon on the left of the run (the region's side).
    const Vector2d a = at(i), d = (at(i + best) - a) / length;
    bool support = true;
    for (const auto& p : polygon) support = support && cross2(d, p - a) >= -tolerance_mm;
    if (mode == RunSupport::EndsOnly) {
      // Where the run ends the boundary turns into the region at one end at
      // least (the vertex next to it lies on the left, beyond the
      // tolerance): a wall meets the plane there. At the other end the
      // second structure may rise beyond the line.
      const bool first_left = cross2(d, at(i - 1) - a) > tolerance_mm,
                 last_left = cross2(d, at(i + best + 1) - a) > tolerance_mm;
      support = !support && (first_left || last_left);
    }
    if (support) runs.push_back({i, best, length});
  }
  std::sort(runs.begin(), runs.end(), [](const Run& x, const Run& y) {
    return x.length != y.length ? x.length > y.length : x.start < y.start;
  });
  std::vector<char> taken(static_cast<std::size_t>(n), 0);
  std::vector<std::pair<int, int>> out;
  for (const auto& r : runs) {
    bool free = true;
    for (int q = 0; q <= r.count && free; ++q)
      free = !taken[static_cast<std::size_t>((r.start + q) % n)];
    if (!free) continue;
    for (int q = 0; q <= r.count; ++q) taken[static_cast<std::size_t>((r.start + q) % n)] = 1;
    out.emplace_back(r.start, (r.start + r.count) % n);
  }
  return out;
}

}  // namespace

std::vector<std::pair<int, int>> straight_runs(const Polygon2& polygon, double tolerance_mm,
                                               double min_length_mm) {
  return runs_of(polygon, tolerance_mm, min_length_mm, RunSupport::Whole);
}

std::vector<std::pair<int, int>> partial_straight_runs(const Polygon2& polygon, double tolerance_mm,
                                                       double min_length_mm) {
  return runs_of(polygon, tolerance_mm, min_length_mm, RunSupport::EndsOnly);
}

namespace {

// The straight runs of every drawn contour of the stack, whole ones first
// per contour, then (with partial planes) the partial ones.
std::vector<Chord> collect_chords(const ContourStack& stack, const CutPlaneParams& params) {
  std::vector<Chord> chords;
  for (std::size_t k = 0; k < stack.layers.size(); ++k) {
    const auto& drawn = stack.layers[k].drawn();
    for (std::size_t c = 0; c < drawn.size(); ++c) {
      const Polygon2& poly = drawn[c];
      if (poly.size() < 3) continue;
      auto runs = straight_runs(poly, params.line_tolerance_mm, params.min_chord_mm);
      const std::size_t whole = runs.size();
      if (params.partial_planes)
        for (const auto& r :
             partial_straight_runs(poly, params.line_tolerance_mm, params.min_chord_mm))
          runs.push_back(r);
      for (std::size_t r = 0; r < runs.size(); ++r) {
        const auto [i, j] = runs[r];
        Chord ch;
        ch.partial = r >= whole;
        ch.layer = static_cast<int>(k);
        ch.contour = static_cast<int>(c);
        ch.a = poly[static_cast<std::size_t>(i)];
        ch.b = poly[static_cast<std::size_t>(j)];
        const int n = static_cast<int>(poly.size());
        for (int q = i;; q = (q + 1) % n) {
          ch.points.push_back(poly[static_cast<std::size_t>(q)]);
          if (q == j) break;
        }
        chords.push_back(std::move(ch));
      }
    }
  }
  return chords;
}

Vector2d chord_direction(const Chord& c) { return Vector2d((c.b - c.a).normalized()); }

// The largest set of free chords (most chords, then the least residual) on
// one plane: seeded by every pair on different layers with directions
// within max_angle_deg, joined by every other free chord along the plane.
struct ChordSet {
  std::vector<std::size_t> chords;
  double residual = 0;
  Vector3d normal = Vector3d::Zero(), centroid = Vector3d::Zero();
};

ChordSet largest_coplanar_set(const ContourStack& stack, const std::vector<Chord>& chords,
                              const std::vector<char>& used, const CutPlaneParams& params) {
  const double cos_max = std::cos(params.max_angle_deg * std::numbers::pi / 180.0);
  const double plane_tol = 2 * params.line_tolerance_mm;
  auto points3 = [&](const std::vector<std::size_t>& set) {
    std::vector<Vector3d> x;
    for (std::size_t q : set)
      for (const auto& w : chords[q].points)
        x.push_back(stack.to_patient(
            w, stack.layers[static_cast<std::size_t>(chords[q].layer)].position_mm));
    return x;
  };
  ChordSet best;
  for (std::size_t p = 0; p < chords.size(); ++p)
    for (std::size_t q = p + 1; q < chords.size(); ++q) {
      if (used[p] || used[q] || chords[p].layer == chords[q].layer ||
          chord_direction(chords[p]).dot(chord_direction(chords[q])) < cos_max)
        continue;
      Vector3d centroid;
      auto [normal, residual] = fit_plane(points3({p, q}), centroid);
      if (residual > plane_tol) continue;
      // Every other free chord along the same plane and direction joins.
      std::vector<std::size_t> set{p, q};
      for (std::size_t r = 0; r < chords.size(); ++r) {
        if (used[r] || r == p || r == q ||
            chord_direction(chords[r]).dot(chord_direction(chords[p])) < cos_max)
          continue;
        bool on = true;
        for (const auto& x : points3({r}))
          on = on && std::abs(normal.dot(x - centroid)) <= plane_tol;
        if (on) set.push_back(r);
      }
      std::sort(set.begin(), set.end());
      std::tie(normal, residual) = fit_plane(points3(set), centroid);
      if (residual > plane_tol) continue;
      if (set.size() > best.chords.size() ||
          (set.size() == best.chords.size() && residual < best.residual))
        best = {set, residual, normal, centroid};
    }
  return best;
}

// Whether `plane` bounds the shape: every contour of every layer on its
// inside (a line that merely happens to hold straight runs of two layers,
// joins of contour pieces or flat stretches of a noisy wall, passes through
// other layers' contours); and whether it bounds one side, as a partial
// plane does: it bounds one structure and another crosses it, so beyond
// the chords' layers on the side where the plane's half-plane grows
// (toward the apex of a valve plane) every contour lies inside, and on the
// other side some layer lies wholly beyond the line. Distances in each
// slice, from the plane's line there.
struct Support {
  bool bounds = true, bounds_one_side = true;
};

Support support_of(const CutPlane& plane, const std::vector<std::size_t>& set,
                   const std::vector<Chord>& chords, const ContourStack& stack,
                   const CutPlaneParams& params) {
  Support s;
  bool wholly_beyond = false;
  double c_max = -std::numeric_limits<double>::infinity(),
         c_min = std::numeric_limits<double>::infinity();
  for (std::size_t q : set) {
    const double c =
        half_plane_on_layer(plane, stack,
                            stack.layers[static_cast<std::size_t>(chords[q].layer)].position_mm)
            .c;
    c_max = std::max(c_max, c);
    c_min = std::min(c_min, c);
  }
  for (std::size_t k = 0; k < stack.layers.size(); ++k) {
    const HalfPlane2 h = half_plane_on_layer(plane, stack, stack.layers[k].position_mm);
    bool all_beyond = !stack.layers[k].contours.empty();
    for (const auto& poly : stack.layers[k].contours) {
      if (reach_beyond(poly, h) > params.support_tolerance_mm) {
        s.bounds = false;
        if (h.c > c_max) s.bounds_one_side = false;
      }
      all_beyond =
          all_beyond && reach_beyond(poly, HalfPlane2{-h.m, -h.c}) < -params.support_tolerance_mm;
    }
    wholly_beyond = wholly_beyond || (h.c < c_min && all_beyond);
  }
  s.bounds_one_side = s.bounds_one_side && wholly_beyond;
  // Evidence for a partial plane must be denser than a pixel trace: a
  // contour traced along the pixel grid (biv-me's guide points) has
  // straight runs on every wall, a vertex per pixel, and the one-sided
  // test above does not rule out their planes. Exact sections sample the
  // line finely.
  const bool dense = std::all_of(set.begin(), set.end(), [&](std::size_t q) {
    const double len = (chords[q].b - chords[q].a).norm();
    return static_cast<double>(chords[q].points.size() - 1) *
               params.partial_max_vertex_spacing_mm >=
           len;
  });
  s.bounds_one_side = s.bounds_one_side && dense;
  return s;
}

}  // namespace

std::vector<CutPlane> detect_cut_planes(const ContourStack& stack, const CutPlaneParams& params) {
  validate(params);
  std::vector<CutPlane> planes;
  if (!params.enabled) return planes;
  const std::vector<Chord> chords = collect_chords(stack, params);
  // Two passes: the whole chords alone, as without partial planes (so
  // that partial chords never take part in, or use up the chords of, a
  // plane that bounds the shape), then the partial chords with the whole
  // chords no plane has taken, for partial planes only.
  std::vector<char> used(chords.size(), 0), taken(chords.size(), 0);
  for (int pass = 0; pass < (params.partial_planes ? 2 : 1); ++pass) {
    for (std::size_t q = 0; q < chords.size(); ++q)
      used[q] = taken[q] || (pass == 0 && chords[q].partial);
    for (;;) {
      const ChordSet best = largest_coplanar_set(stack, chords, used, params);
      if (best.chords.empty()) break;
      for (std::size_t q : best.chords) used[q] = 1;
      std::vector<int> layers;
      for (std::size_t q : best.chords) layers.push_back(chords[q].layer);
      std::sort(layers.begin(), layers.end());
      layers.erase(std::unique(layers.begin(), layers.end()), layers.end());
      if (static_cast<int>(layers.size()) < params.min_layers) continue;
      // A plane that cuts two layers cuts the layers between them too.
      if (layers.back() - layers.front() + 1 != static_cast<int>(layers.size())) continue;
      // Steeper planes barely move across a section from one layer to the next.
      if (std::abs(best.normal.dot(stack.normal)) <
          std::cos(params.max_tilt_deg * std::numbers::pi / 180.0))
        continue;
      // The region on the left of each chord must lie on one side of the plane.
      int sides = 0;
      for (std::size_t q : best.chords) {
        const Vector2d left(-chord_direction(chords[q]).y(), chord_direction(chords[q]).x());
        sides += best.normal.dot(stack.u * left.x() + stack.v * left.y()) < 0 ? 1 : -1;
      }
      if (std::abs(sides) != static_cast<int>(best.chords.size())) continue;
      CutPlane plane;
      plane.normal = sides > 0 ? best.normal : Vector3d(-best.normal);
      plane.offset = plane.normal.dot(best.centroid);
      const Support support = support_of(plane, best.chords, chords, stack, params);
      // A plane whose chords all have their contours wholly behind them but
      // that some other contour crosses is no plane in the first pass (noisy
      // walls poking through a valve plane do that). In the second it is a
      // partial plane when it bounds one side: toward end systole a steep
      // valve plane meets the body on layers that the tract does not cross,
      // so no chord is partial, while on a layer beyond them only the tract
      // is left. Otherwise a partial plane has a partial chord.
      const bool partial_chord = std::any_of(best.chords.begin(), best.chords.end(),
                                             [&](std::size_t q) { return chords[q].partial; });
      const bool whole_partial =
          pass == 1 && !partial_chord && !support.bounds && support.bounds_one_side;
      if ((!support.bounds || pass == 1) && !partial_chord && !whole_partial) continue;
      plane.partial = partial_chord || whole_partial;
      if (plane.partial && (!params.partial_planes || !support.bounds_one_side)) continue;
      plane.max_residual_mm = best.residual;
      for (std::size_t q : best.chords) {
        plane.chords.push_back(chords[q]);
        taken[q] = 1;
      }
      planes.push_back(std::move(plane));
    }
  }
  return planes;
}

HalfPlane2 half_plane_on_layer(const CutPlane& plane, const ContourStack& stack,
                               double position_mm) {
  const Vector2d m(plane.normal.dot(stack.u), plane.normal.dot(stack.v));
  const double c =
      plane.offset - plane.normal.dot(stack.origin) - plane.normal.dot(stack.normal) * position_mm;
  const double len = m.norm();
  return {m / len, c / len};
}

namespace {

// plane_cut_interpolate across a partial plane (see its contract): every
// field on one grid over both sides.
std::vector<std::vector<Polygon2>> partial_plane_interpolate(const CutSide& sa, const CutSide& sb,
                                                             const std::vector<double>& ts,
                                                             double gap_mm, double spacing_mm,
                                                             double g) {
  auto reversed = [](const HalfPlane2& h) { return HalfPlane2{-h.m, -h.c}; };
  // The parts of a polygon on the inside of a half-plane; nullopt where the
  // polygon is not simple (its crossings with the line do not pair up).
  auto parts = [&](const Polygon2& p, const HalfPlane2& h) -> std::optional<std::vector<Polygon2>> {
    std::vector<Polygon2> out;
    if (p.empty()) return out;
    const auto pieces = clip_to_half_plane(p, h);
    const bool some_inside = reach_beyond(p, reversed(h)) > 0;
    if (pieces.empty() && some_inside) return std::nullopt;
    for (const auto& q : pieces)
      if (q.size() >= 3 && signed_area(q) > 0) out.push_back(q);
    return out;
  };
  Vector2d lo = sa.contour[0], hi = sa.contour[0];
  for (const auto* p : {&sa.contour, &sb.contour})
    for (const auto& q : *p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  lo -= Vector2d::Constant(std::max(4 * g, 0.25 * gap_mm));
  hi += Vector2d::Constant(std::max(4 * g, 0.25 * gap_mm));
  ScalarGrid2 shape = grid_covering(lo, hi, g, 0.0);  // the grid of every field
  const std::size_t N = shape.values.size();
  constexpr double kFar = 1e6;  // outside everything, finite so that blends stay finite
  auto field = [&](const std::vector<Polygon2>& polys) {
    ScalarGrid2 f = signed_distance_grid(polys, lo, hi, g);  // laid out as `shape`
    for (auto& v : f.values) v = std::min(v, kFar);
    return f;
  };
  auto line_field = [&](const HalfPlane2& h) {
    std::vector<double> l(N);
    for (int j = 0; j < shape.ny; ++j)
      for (int i = 0; i < shape.nx; ++i)
        l[static_cast<std::size_t>(j) * static_cast<std::size_t>(shape.nx) +
          static_cast<std::size_t>(i)] = h.m.dot(shape.origin + g * Vector2d(i, j)) - h.c;
    return l;
  };
  struct Side {
    std::vector<double> sd, sd_in,
        sd_out;                           // the whole contour, its parts inside and beyond the line
    std::vector<double> ext_in, ext_out;  // the same extrapolated to the other side's layer
    std::vector<double> line;             // <= 0 inside
  };
  auto side_of = [&](const CutSide& s) -> std::optional<Side> {
    const auto in = parts(s.contour, s.half_plane), out = parts(s.contour, reversed(s.half_plane));
    if (!in || !out) return std::nullopt;
    Side r;
    r.line = line_field(s.half_plane);
    r.sd = field({s.contour}).values;
    r.sd_in = field(*in).values;
    r.sd_out = field(*out).values;
    r.ext_in = r.sd_in;
    r.ext_out = r.sd_out;
    if (!s.beyond.empty()) {
      // Extrapolation through the partner beyond, part by part, where the
      // part's signed distance is its wall's (not the line's) and the
      // partner has that part.
      const auto bin = parts(s.beyond, s.beyond_half_plane),
                 bout = parts(s.beyond, reversed(s.beyond_half_plane));
      if (!bin || !bout) return std::nullopt;
      const double w = gap_mm / s.beyond_mm;
      auto extrapolate = [&](std::vector<double>& e, const std::vector<double>& own,
                             const std::vector<Polygon2>& partner, bool own_empty) {
        if (partner.empty() || own_empty) return;
        const std::vector<double> sf = field(partner).values;
        for (std::size_t c = 0; c < N; ++c)
          if (std::abs(r.line[c]) > std::abs(own[c]) + g) e[c] = own[c] + w * (own[c] - sf[c]);
      };
      extrapolate(r.ext_in, r.sd_in, *bin, in->empty());
      extrapolate(r.ext_out, r.sd_out, *bout, out->empty());
    }
    return r;
  };
  const auto A = side_of(sa), B = side_of(sb);
  if (!A || !B) return {};
  // The walls on each side: own part, and the other's part where it lies
  // beyond own line (from two cells inside it) but on the other's side.
  std::vector<double> wa(N), wb(N), ba(N), bb(N);
  for (std::size_t c = 0; c < N; ++c) {
    wa[c] = std::min(A->sd[c], std::max({B->ext_in[c], -A->line[c] - 2 * g, B->line[c]}));
    wb[c] = std::min(B->sd[c], std::max({A->ext_in[c], -B->line[c] - 2 * g, A->line[c]}));
    ba[c] = std::min(A->sd_out[c], std::max({B->ext_out[c], A->line[c] - 2 * g, -B->line[c]}));
    bb[c] = std::min(B->sd_out[c], std::max({A->ext_out[c], B->line[c] - 2 * g, -A->line[c]}));
  }
  std::vector<std::vector<Polygon2>> out;
  ScalarGrid2 blend = shape;
  for (double t : ts) {
    Vector2d m = (1 - t) * sa.half_plane.m + t * sb.half_plane.m;
    const double len = m.norm();
    if (!(len > 0)) return {};
    const HalfPlane2 h{m / len, ((1 - t) * sa.half_plane.c + t * sb.half_plane.c) / len};
    const std::vector<double> l = line_field(h);
    for (std::size_t c = 0; c < N; ++c) {
      const double w = (1 - t) * wa[c] + t * wb[c], b = (1 - t) * ba[c] + t * bb[c];
      blend.values[c] = std::min(std::max(w, l[c]), std::max(b, -l[c] - g));
    }
    std::vector<Polygon2> sections;
    for (auto& loop : iso_contours(blend, 0.0, true, g * g)) {
      const double area = signed_area(loop);
      if (area < -spacing_mm * spacing_mm) return {};  // a hole: the sections hold none
      if (area <= spacing_mm * spacing_mm) continue;
      Polygon2 r = resample_spacing(loop, spacing_mm);
      if (r.size() < 3 || signed_area(r) <= 0 || find_self_intersection(r).first >= 0) return {};
      sections.push_back(std::move(r));
    }
    if (sections.empty()) return {};
    out.push_back(std::move(sections));
  }
  return out;
}

// A side's wall W = own u (V \ own half-plane): the own polygon itself
// where the other lies inside its half-plane (the less cut side), else the
// own region united with the other side's region extrapolated to this layer
// (V) in the strip between the two lines. Signed distances on the grid of
// `grid_mm` over [lo, hi]. Empty where W is not one region.
Polygon2 wall_of(const CutSide& own, const CutSide& other, const Vector2d& lo, const Vector2d& hi,
                 double grid_mm, double gap_mm) {
  const HalfPlane2& h = own.half_plane;
  if (reach_beyond(other.contour, h) <= grid_mm) return own.contour;
  const ScalarGrid2 so = signed_distance_grid({own.contour}, lo, hi, grid_mm);
  // The borrowed region lies in the strip between the two lines (from 2
  // grid cells inside this side's, so that the union has no seam there):
  // the other side's fields are sampled on the window of the grid that
  // covers the strip, and the region is empty elsewhere.
  auto beyond_line = [&](const Vector2d& x) { return -(h.m.dot(x) - h.c) - 2 * grid_mm; };
  auto within_other = [&](const Vector2d& x) {
    return other.half_plane.m.dot(x) - other.half_plane.c;
  };
  Polygon2 box{so.origin, so.origin + Vector2d((so.nx - 1) * grid_mm, 0),
               so.origin + Vector2d((so.nx - 1) * grid_mm, (so.ny - 1) * grid_mm),
               so.origin + Vector2d(0, (so.ny - 1) * grid_mm)};
  std::vector<Polygon2> strip;
  for (const auto& piece : clip_to_half_plane(box, {-h.m, -h.c + 3 * grid_mm}))
    for (auto& part : clip_to_half_plane(piece, {other.half_plane.m, other.half_plane.c + grid_mm}))
      strip.push_back(std::move(part));
  if (strip.empty()) return {};
  Vector2d slo = strip[0][0], shi = strip[0][0];
  for (const auto& piece : strip)
    for (const auto& q : piece) {
      slo = slo.cwiseMin(q);
      shi = shi.cwiseMax(q);
    }
  const int i0 = std::max(0, static_cast<int>(std::floor((slo.x() - so.origin.x()) / grid_mm)) - 1);
  const int j0 = std::max(0, static_cast<int>(std::floor((slo.y() - so.origin.y()) / grid_mm)) - 1);
  const int i1 =
      std::min(so.nx - 1, static_cast<int>(std::ceil((shi.x() - so.origin.x()) / grid_mm)) + 1);
  const int j1 =
      std::min(so.ny - 1, static_cast<int>(std::ceil((shi.y() - so.origin.y()) / grid_mm)) + 1);
  const Vector2d wlo = so.origin + grid_mm * Vector2d(i0, j0);
  const Vector2d whi =
      so.origin + grid_mm * Vector2d(i1 - 0.5, j1 - 0.5);  // ceil gives i1 - i0 + 1 columns
  const ScalarGrid2 sx = signed_distance_grid({other.contour}, wlo, whi, grid_mm);
  // The other side's region extrapolated to this layer, where its signed
  // distance is its wall's: within its own chord's reach (the distance to
  // its line no more than to its boundary) it is the chord's, and taken as is.
  std::vector<double> v = sx.values;
  if (!other.beyond.empty()) {
    const ScalarGrid2 sf = signed_distance_grid({other.beyond}, wlo, whi, grid_mm);
    const double w = gap_mm / other.beyond_mm;
    const HalfPlane2& ho = other.half_plane;
    // Only a side that reaches its line has a chord there.
    const bool chorded = reach_beyond(other.contour, ho) > -grid_mm;
    for (int j = 0; j < sx.ny; ++j)
      for (int i = 0; i < sx.nx; ++i) {
        const std::size_t c = static_cast<std::size_t>(j) * static_cast<std::size_t>(sx.nx) +
                              static_cast<std::size_t>(i);
        const Vector2d x = sx.origin + Vector2d(i * sx.spacing.x(), j * sx.spacing.y());
        if (!chorded || std::abs(ho.m.dot(x) - ho.c) > std::abs(sx.values[c]) + grid_mm)
          v[c] = sx.values[c] + w * (sx.values[c] - sf.values[c]);
      }
  }
  ScalarGrid2 g = so;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
                            static_cast<std::size_t>(i);
      const std::size_t cw = static_cast<std::size_t>(j - j0) * static_cast<std::size_t>(sx.nx) +
                             static_cast<std::size_t>(i - i0);
      const Vector2d x = g.origin + Vector2d(i * g.spacing.x(), j * g.spacing.y());
      g.values[c] = std::min(so.values[c], std::max({v[cw], beyond_line(x), within_other(x)}));
    }
  Polygon2 main;
  double main_area = 0, rest = 0;
  for (auto& loop : iso_contours(g, 0.0, true, grid_mm * grid_mm)) {
    const double area = signed_area(loop);
    if (area <= 0) return {};  // a hole: not one region
    if (area > main_area) {
      rest += main_area;
      main_area = area;
      main = std::move(loop);
    } else {
      rest += area;
    }
  }
  if (main.empty() || rest > 0.01 * main_area) return {};
  return main;
}

}  // namespace

std::vector<std::vector<Polygon2>> plane_cut_interpolate(
    const CutSide& sa, const CutSide& sb, const std::vector<double>& ts, double gap_mm,
    double spacing_mm, const CutPlaneParams& params, const CorrespondenceParams& correspondence) {
  const double grid_mm = params.grid_mm;
  for (double t : ts)
    if (!(t > 0 && t < 1))
      throw InvalidInputError("plane_cut_interpolate: fractions must lie in (0, 1)");
  for (const CutSide* side : {&sa, &sb}) {
    if (side->contour.size() < 3 || (!side->beyond.empty() && side->beyond.size() < 3))
      throw InvalidInputError("plane_cut_interpolate: a polygon has fewer than 3 points");
    if (!side->beyond.empty() && !finite_positive(side->beyond_mm))
      throw InvalidInputError("plane_cut_interpolate: beyond_mm must be finite and > 0");
  }
  if (!finite_positive(gap_mm) || !finite_positive(spacing_mm) || !finite_positive(grid_mm))
    throw InvalidInputError("plane_cut_interpolate: gap, spacing and grid must be finite and > 0");
  const Polygon2 &a = sa.contour, &b = sb.contour;
  const HalfPlane2 &ha = sa.half_plane, &hb = sb.half_plane;
  auto outside = [](const Polygon2& p, const HalfPlane2& h, double tol) {
    return reach_beyond(p, h) > tol;
  };
  Vector2d lo = a[0], hi = a[0];
  for (const auto* p : {&a, &b})
    for (const auto& q : *p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  // The walls: the two sides' extent and a margin for extrapolated ones.
  lo -= Vector2d::Constant(std::max(4 * grid_mm, 0.25 * gap_mm));
  hi += Vector2d::Constant(std::max(4 * grid_mm, 0.25 * gap_mm));
  // The plane bounds the shape only if each side lies within its own
  // half-plane; otherwise it bounds one structure of a union.
  if (outside(a, ha, grid_mm) || outside(b, hb, grid_mm)) {
    if (!params.partial_planes) return {};
    return partial_plane_interpolate(sa, sb, ts, gap_mm, spacing_mm, grid_mm);
  }
  const Polygon2 wa = wall_of(sa, sb, lo, hi, grid_mm, gap_mm),
                 wb = wall_of(sb, sa, lo, hi, grid_mm, gap_mm);
  if (wa.size() < 3 || wb.size() < 3) return {};
  const Polygon2 ra = resample_spacing(wa, spacing_mm), rb = resample_spacing(wb, spacing_mm);
  const ContourCorrespondence corr = correspond_contours(ra, rb, gap_mm, correspondence);
  const ArcLengthCurve ca(ra), cb(rb);
  const std::size_t n = corr.fa.size() - 1;
  // Cubic Hermite through the corresponding points, with tangents from the
  // partners beyond that the plane does not cut (a cut partner's points
  // follow its cut, not the wall); the chord where there is none.
  std::vector<Vector2d> P0(n), P1(n), M0(n), M1(n);
  for (std::size_t q = 0; q < n; ++q) {
    P0[q] = ca.at(corr.fa[q]);
    P1[q] = cb.at(corr.fb[q]);
    M0[q] = M1[q] = (P1[q] - P0[q]) / gap_mm;
  }
  if (!sa.beyond.empty() && !sa.beyond_is_cut) {
    const Polygon2 rp = resample_spacing(sa.beyond, spacing_mm);
    const ContourCorrespondence c = correspond_contours(rp, ra, sa.beyond_mm, correspondence);
    const ArcLengthCurve cp(rp);
    for (std::size_t q = 0; q < n; ++q)
      M0[q] = (P1[q] - cp.at(c.a_of_b(corr.fa[q]))) / (gap_mm + sa.beyond_mm);
  }
  if (!sb.beyond.empty() && !sb.beyond_is_cut) {
    const Polygon2 rn = resample_spacing(sb.beyond, spacing_mm);
    const ContourCorrespondence c = correspond_contours(rb, rn, sb.beyond_mm, correspondence);
    const ArcLengthCurve cn(rn);
    for (std::size_t q = 0; q < n; ++q)
      M1[q] = (cn.at(c.b_of_a(corr.fb[q])) - P0[q]) / (gap_mm + sb.beyond_mm);
  }
  std::vector<std::vector<Polygon2>> out;
  for (double t : ts) {
    const Polygon2 w = hermite_section(P0, P1, M0, M1, gap_mm, t, spacing_mm);
    if (w.empty()) return {};
    Vector2d m = (1 - t) * ha.m + t * hb.m;
    const double len = m.norm();
    if (!(len > 0)) return {};
    const HalfPlane2 h{m / len, ((1 - t) * ha.c + t * hb.c) / len};
    std::vector<Polygon2> sections;
    for (auto& piece : clip_to_half_plane(w, h)) {
      if (piece.size() < 3 || signed_area(piece) <= spacing_mm * spacing_mm) continue;
      Polygon2 r = resample_spacing(piece, spacing_mm);
      if (signed_area(r) <= 0 || find_self_intersection(r).first >= 0) return {};
      sections.push_back(std::move(r));
    }
    if (sections.empty()) return {};
    out.push_back(std::move(sections));
  }
  return out;
}

}  // namespace rvbench::recon
