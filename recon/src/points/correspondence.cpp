#include "points/correspondence.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "rvbench/errors.h"

namespace rvbench::recon {
using Eigen::Vector2d;

ArcLengthCurve::ArcLengthCurve(Polygon2 polygon) : points_(std::move(polygon)) {
  const std::size_t n = points_.size();
  arc_.assign(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    arc_[i + 1] = arc_[i] + (points_[(i + 1) % n] - points_[i]).norm();
  for (auto& a : arc_) a /= arc_[n];
}

Vector2d ArcLengthCurve::at(double f) const {
  f -= std::floor(f);
  const auto it = std::upper_bound(arc_.begin(), arc_.end(), f);
  const std::size_t seg =
      std::min<std::size_t>(static_cast<std::size_t>(it - arc_.begin()) - 1, points_.size() - 1);
  const double len = arc_[seg + 1] - arc_[seg];
  const double t = len > 0 ? (f - arc_[seg]) / len : 0;
  return points_[seg] + t * (points_[(seg + 1) % points_.size()] - points_[seg]);
}

namespace {

// Fraction on the other curve for f on this one, along the path (xs, ys):
// xs spans [xs[0], xs[0] + 1], both non-decreasing.
double lookup(const std::vector<double>& xs, const std::vector<double>& ys, double f) {
  double turns = std::floor(f - xs.front());
  double g = f - turns;
  // Rounding can leave g a hair outside [xs.front(), xs.back()).
  if (g >= xs.back()) {
    g -= 1;
    turns += 1;
  }
  if (g < xs.front()) g = xs.front();
  const auto lo = std::lower_bound(xs.begin(), xs.end(), g);
  const auto hi = std::upper_bound(xs.begin(), xs.end(), g);
  double y;
  if (lo != hi) {  // g is a node (or a run of nodes) of the path: the middle of the run
    y = 0.5 * (ys[static_cast<std::size_t>(lo - xs.begin())] +
               ys[static_cast<std::size_t>(hi - xs.begin()) - 1]);
  } else {
    // xs[k-1] < g < xs[k], so the span is not empty.
    const std::size_t k = static_cast<std::size_t>(hi - xs.begin());
    const double t = (g - xs[k - 1]) / (xs[k] - xs[k - 1]);
    y = ys[k - 1] + t * (ys[k] - ys[k - 1]);
  }
  return y + turns;
}

// Area of the triangle (p, q, r) with p and q on one plane and r on the
// other, gap_mm away.
double band_triangle_area(const Vector2d& p, const Vector2d& q, const Vector2d& r, double gap_mm) {
  const Vector2d d = q - p, e = r - p;
  const double z = d.x() * e.y() - d.y() * e.x();
  return 0.5 * std::sqrt(gap_mm * gap_mm * d.squaredNorm() + z * z);
}

// Cyclic shift (as an arc fraction) aligning b to a: a(f) <-> b(f + shift),
// of least summed squared distance over n equally spaced fractions.
double best_shift(const ArcLengthCurve& a, const ArcLengthCurve& b) {
  const int n = static_cast<int>(std::max(a.size(), b.size()));
  std::vector<Vector2d> pa(n), pb(n);
  for (int i = 0; i < n; ++i) {
    pa[i] = a.at(static_cast<double>(i) / n);
    pb[i] = b.at(static_cast<double>(i) / n);
  }
  double best = std::numeric_limits<double>::infinity();
  int best_s = 0;
  for (int s = 0; s < n; ++s) {
    double cost = 0;
    for (int i = 0; i < n && cost < best; ++i) cost += (pa[i] - pb[(i + s) % n]).squaredNorm();
    if (cost < best) {
      best = cost;
      best_s = s;
    }
  }
  return static_cast<double>(best_s) / n;
}

struct Band {
  std::vector<std::pair<std::size_t, std::size_t>>
      nodes;  // (i, j) steps from the start pair, 0..(na, nb)
  double cost = std::numeric_limits<double>::infinity();
};

// Least-cost monotone path from vertex pair (ia0, jb0) once around both
// contours; steps along a, along b, or both. step_costs(i, j): the costs of
// stepping into (i, j) (offsets from the start) along a, along b and
// diagonally, each asked for only where that step exists (i > 0, j > 0,
// both); a node's costs come from one call, so what they share is
// computed once.
template <class StepCosts>
Band least_cost_path(std::size_t na, std::size_t nb, bool pruned, const StepCosts& step_costs) {
  const std::size_t w = nb + 1;
  constexpr double inf = std::numeric_limits<double>::infinity();
  // An upper bound: the cost of one path, the staircase nearest the
  // diagonal (diagonal steps where they exist), summed in path order as the
  // recursion sums it. Then the optimum is at most `bound` (rounding is
  // monotone), and so is every node on its path: the steps cost >= 0, up to
  // rounding (1 - cos of unit normals can be -1e-16), which `limit`'s margin covers.
  // A node costlier than that cannot lie on the optimal path, nor can what
  // only it reaches, and is left out (pruned dynamic time warping, Silva and
  // Batista 2016): the same optimum, the same path, tie for tie.
  double bound = pruned ? 0 : inf;
  if (pruned) {
    std::size_t i = 0, j = 0;
    while (i < na || j < nb) {
      const std::size_t ahead = (i + 1) * nb,
                        behind = (j + 1) * na;  // compare (i+1)/na with (j+1)/nb
      int step;                                 // 0 along a, 1 along b, 2 both
      if (j == nb || (i < na && ahead < behind))
        step = 0;
      else if (i == na || ahead > behind)
        step = 1;
      else
        step = 2;
      if (step != 1) ++i;
      if (step != 0) ++j;
      double c = step_costs(i, j)[static_cast<std::size_t>(step)];
      if (step == 2 && !std::isfinite(c)) {  // no diagonal step here: along a, then along b
        c = step_costs(i, j - 1)[0];
        bound += c;
        c = step_costs(i, j)[1];
      }
      bound += c;
    }
  }
  const double limit = bound + 1e-9 * std::max(1.0, std::abs(bound));
  std::vector<double> cost((na + 1) * w, inf);
  std::vector<std::uint8_t> from((na + 1) * w, 0);  // 1: along a, 2: along b, 3: both
  for (bool prune : {std::isfinite(bound), false}) {
    cost[0] = 0;
    // Columns of the previous row within the limit: [first, last].
    std::size_t first = 0, last = 0;
    for (std::size_t i = 0; i <= na; ++i) {
      std::size_t row_first = nb + 1, row_last = 0;
      for (std::size_t j = i == 0 ? 0 : first; j <= nb; ++j) {
        if (i == 0 && j == 0) {
          row_first = 0;
          continue;
        }
        const std::array<double, 3> c = step_costs(i, j);
        double best = inf;
        std::uint8_t step = 0;
        if (i > 0) {
          best = cost[(i - 1) * w + j] + c[0];
          step = 1;
        }
        if (j > 0 && cost[i * w + j - 1] + c[1] < best) {
          best = cost[i * w + j - 1] + c[1];
          step = 2;
        }
        if (i > 0 && j > 0 && cost[(i - 1) * w + j - 1] + c[2] < best) {
          best = cost[(i - 1) * w + j - 1] + c[2];
          step = 3;
        }
        cost[i * w + j] = best;
        from[i * w + j] = step;
        if (!prune || best <= limit) {
          row_first = std::min(row_first, j);
          row_last = j;
        } else if (i == 0 || j > last) {
          break;  // beyond the previous row's reach: only steps along b follow, from here
        }
      }
      if (row_first > nb) break;  // nothing within the limit: cannot happen (the bound's path)
      first = row_first;
      last = row_last;
    }
    if (std::isfinite(cost[na * w + nb]) || !prune) break;
    // Not reached within the limit (cannot happen, see above): all of it.
    std::fill(cost.begin(), cost.end(), inf);
  }
  Band band;
  band.cost = cost[na * w + nb];
  std::size_t i = na, j = nb;
  band.nodes.push_back({i, j});
  while (i > 0 || j > 0) {
    const std::uint8_t s = from[i * w + j];
    if (s & 1) --i;
    if (s & 2) --j;
    band.nodes.push_back({i, j});
  }
  std::reverse(band.nodes.begin(), band.nodes.end());
  return band;
}

// Unit outward normals at the vertices of a CCW polygon, from the chord
// over +-k vertices (k vertices about smoothing_mm of arc): robust to
// contouring noise.
std::vector<Vector2d> vertex_normals(const Polygon2& p, double smoothing_mm) {
  const std::size_t n = p.size();
  const double spacing = perimeter(p) / static_cast<double>(n);
  const std::size_t k = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::lround(smoothing_mm / spacing)), 1, n / 4 + 1);
  std::vector<Vector2d> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector2d t = p[(i + k) % n] - p[(i + n - k % n) % n];
    const double len = t.norm();
    out[i] = len > 0 ? Vector2d(t.y() / len, -t.x() / len) : Vector2d(0, 0);
  }
  return out;
}

Band best_band(const Polygon2& a, const Polygon2& b, std::size_t ia0, std::size_t jb0,
               double gap_mm, const CorrespondenceParams& params, const std::vector<Vector2d>& na_v,
               const std::vector<Vector2d>& nb_v) {
  const std::size_t na = a.size(), nb = b.size();
  auto A = [&](std::size_t i) -> const Vector2d& { return a[(ia0 + i) % na]; };
  auto B = [&](std::size_t j) -> const Vector2d& { return b[(jb0 + j) % nb]; };
  if (params.method == CorrespondenceMethod::MinimalArea)
    return least_cost_path(na, nb, params.pruned, [&](std::size_t i, std::size_t j) {
      constexpr double none =
          std::numeric_limits<double>::infinity();  // no diagonal step: a band of triangles
      return std::array<double, 3>{i > 0 ? band_triangle_area(A(i - 1), A(i), B(j), gap_mm) : none,
                                   j > 0 ? band_triangle_area(B(j - 1), B(j), A(i), gap_mm) : none,
                                   none};
    });
  // Matched normals: each pair costs its squared distance in units of the
  // gap plus normal_weight (1 - cos) of the angle between the normals,
  // weighted by the arc length the step covers on both contours.
  // Edge lengths before vertex i (offsets from the start), so a step costs
  // one pair cost and no square root.
  std::vector<double> la(na + 1, 0.0), lb(nb + 1, 0.0);
  for (std::size_t i = 1; i <= na; ++i) la[i] = (A(i) - A(i - 1)).norm();
  for (std::size_t j = 1; j <= nb; ++j) lb[j] = (B(j) - B(j - 1)).norm();
  std::vector<Vector2d> pa(na + 1), pb(nb + 1), qa(na + 1), qb(nb + 1);
  for (std::size_t i = 0; i <= na; ++i) {
    pa[i] = A(i);
    qa[i] = na_v[(ia0 + i) % na];
  }
  for (std::size_t j = 0; j <= nb; ++j) {
    pb[j] = B(j);
    qb[j] = nb_v[(jb0 + j) % nb];
  }
  const double inv_gap2 = 1.0 / (gap_mm * gap_mm), wn = params.normal_weight;
  return least_cost_path(na, nb, params.pruned, [&](std::size_t i, std::size_t j) {
    const double pair = (pa[i] - pb[j]).squaredNorm() * inv_gap2 + wn * (1 - qa[i].dot(qb[j]));
    return std::array<double, 3>{pair * la[i], pair * lb[j], pair * (la[i] + lb[j])};
  });
}

}  // namespace

double ContourCorrespondence::b_of_a(double f) const { return lookup(fa, fb, f); }
double ContourCorrespondence::a_of_b(double f) const { return lookup(fb, fa, f); }

Polygon2 hermite_section(const std::vector<Eigen::Vector2d>& p0,
                         const std::vector<Eigen::Vector2d>& p1,
                         const std::vector<Eigen::Vector2d>& m0,
                         const std::vector<Eigen::Vector2d>& m1, double gap_mm, double t,
                         double spacing_mm) {
  const std::size_t n = p0.size();
  const double h00 = 2 * t * t * t - 3 * t * t + 1, h10 = t * t * t - 2 * t * t + t;
  const double h01 = -2 * t * t * t + 3 * t * t, h11 = t * t * t - t * t;
  Polygon2 cubic(n), linear(n);
  for (std::size_t q = 0; q < n; ++q) {
    cubic[q] = h00 * p0[q] + h10 * gap_mm * m0[q] + h01 * p1[q] + h11 * gap_mm * m1[q];
    linear[q] = (1 - t) * p0[q] + t * p1[q];
  }
  // Checked as resampled: that is the contour a layer gets.
  for (const Polygon2* candidate : {&cubic, &linear}) {
    Polygon2 r = resample_spacing(*candidate, spacing_mm);
    if (signed_area(r) > 0 && find_self_intersection(r).first < 0) return r;
  }
  return {};
}

ContourCorrespondence correspond_contours(const Polygon2& a, const Polygon2& b, double gap_mm,
                                          const CorrespondenceParams& params) {
  if (a.size() < 3 || b.size() < 3)
    throw InvalidInputError("contour correspondence: a contour has fewer than 3 vertices (" +
                            std::to_string(a.size()) + " and " + std::to_string(b.size()) + ")");
  if (!(gap_mm > 0) || !std::isfinite(gap_mm))
    throw InvalidInputError(
        "contour correspondence: the gap between the planes must be positive and finite");
  if (!(params.normal_weight >= 0) || !std::isfinite(params.normal_weight) ||
      !(params.normal_smoothing_mm > 0) || !std::isfinite(params.normal_smoothing_mm))
    throw InvalidInputError(
        "contour correspondence: normal_weight must be finite and >= 0, normal_smoothing_mm finite "
        "and > 0");
  for (const Polygon2* p : {&a, &b}) {
    const double length = perimeter(*p);
    if (!(length > 0) || !std::isfinite(length))
      throw InvalidInputError(
          "contour correspondence: a contour has no finite, positive perimeter");
  }
  const ArcLengthCurve ca(a), cb(b);
  const double shift = best_shift(ca, cb);
  ContourCorrespondence out;
  if (params.method == CorrespondenceMethod::ArcLength) {
    const std::size_t n = std::max(a.size(), b.size());
    for (std::size_t q = 0; q <= n; ++q) {
      const double f = static_cast<double>(q) / static_cast<double>(n);
      out.fa.push_back(f);
      out.fb.push_back(f + shift);
    }
    return out;
  }
  // Start at vertex 0 of a and the vertex of b nearest its arc-length partner.
  std::size_t jb0 = 0;
  {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < b.size(); ++j) {
      double d = std::abs(cb.fraction_of_vertex(j) - shift);
      d = std::min(d, 1 - d);
      if (d < best) {
        best = d;
        jb0 = j;
      }
    }
  }
  std::vector<Vector2d> na_v, nb_v;
  if (params.method == CorrespondenceMethod::MatchedNormals) {
    na_v = vertex_normals(a, params.normal_smoothing_mm);
    nb_v = vertex_normals(b, params.normal_smoothing_mm);
  }
  Band band = best_band(a, b, 0, jb0, gap_mm, params, na_v, nb_v);
  std::size_t ia0 = 0;
  {
    // The first path's start was a guess; the pair halfway along it is on a
    // least-cost path through that guess, a better one to start from.
    const auto [im, jm] = band.nodes[band.nodes.size() / 2];
    const std::size_t ia1 = im % a.size(), jb1 = (jb0 + jm) % b.size();
    Band second = best_band(a, b, ia1, jb1, gap_mm, params, na_v, nb_v);
    if (second.cost < band.cost) {
      band = std::move(second);
      ia0 = ia1;
      jb0 = jb1;
    }
  }
  // Path nodes as fractions, then the midpoints of its steps: a vertex of one
  // contour fanning to several of the other is paired with points along
  // their span, not with each of them in turn.
  auto frac = [](const ArcLengthCurve& c, std::size_t start, std::size_t i) {
    const std::size_t n = c.size(), v = start + i;
    return c.fraction_of_vertex(v % n) + static_cast<double>(v / n);
  };
  std::vector<double> na_f, nb_f;
  for (const auto& [i, j] : band.nodes) {
    na_f.push_back(frac(ca, ia0, i));
    nb_f.push_back(frac(cb, jb0, j));
  }
  for (std::size_t q = 0; q + 1 < na_f.size(); ++q) {
    out.fa.push_back(0.5 * (na_f[q] + na_f[q + 1]));
    out.fb.push_back(0.5 * (nb_f[q] + nb_f[q + 1]));
  }
  out.fa.push_back(out.fa.front() + 1);
  out.fb.push_back(out.fb.front() + 1);
  return out;
}

}  // namespace rvbench::recon
