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

}  // namespace rvbench::recon
