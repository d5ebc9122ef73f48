#include "points/sweep_interpolation.h"

#include <algorithm>
#include <cmath>

#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"

namespace rvbench::recon {
namespace {

// The sweep length L (mm) of each cell of X \ Y (0 elsewhere), from the
// signed distances of X and Y on one grid; the cell's fraction is d / L,
// d = sd_y.
std::vector<double> sweep_lengths(const ScalarGrid2& g, const std::vector<double>& sd_x,
                                  const std::vector<double>& sd_y) {
  const std::size_t N = sd_x.size();
  const auto at = [&](int i, int j) {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
           static_cast<std::size_t>(i);
  };
  std::vector<std::size_t> order;
  for (std::size_t c = 0; c < N; ++c)
    if (sd_x[c] < 0 && sd_y[c] >= 0) order.push_back(c);
  // Farthest from Y first, so that a cell's ascent successor is done before it.
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return sd_y[x] != sd_y[y] ? sd_y[x] > sd_y[y] : x < y;
  });
  std::vector<double> length(N, 0.0);
  // Ascent along 16 directions (knight moves too: paths within 13 deg of
  // the gradient, not 22.5), the boundary test over the 8 touching cells.
  static constexpr int kSteps[16][2] = {{1, 0},  {-1, 0},  {0, 1},  {0, -1}, {1, 1},  {1, -1},
                                        {-1, 1}, {-1, -1}, {2, 1},  {2, -1}, {-2, 1}, {-2, -1},
                                        {1, 2},  {1, -2},  {-1, 2}, {-1, -2}};
  for (const std::size_t c : order) {
    const int i = static_cast<int>(c % static_cast<std::size_t>(g.nx));
    const int j = static_cast<int>(c / static_cast<std::size_t>(g.nx));
    double steepest = 0;
    std::size_t next = c;
    bool next_to_outside = false;
    for (const auto& st : kSteps) {
      const int i2 = i + st[0], j2 = j + st[1];
      if (i2 < 0 || j2 < 0 || i2 >= g.nx || j2 >= g.ny) continue;
      const std::size_t c2 = at(i2, j2);
      if (sd_x[c2] >= 0) {
        next_to_outside = next_to_outside || std::abs(st[0]) + std::abs(st[1]) <= 2;
        continue;
      }
      if (sd_y[c2] < 0) continue;  // the overlap: downhill
      const double slope = (sd_y[c2] - sd_y[c]) / std::hypot(st[0], st[1]);
      if (slope > steepest) {
        steepest = slope;
        next = c2;
      }
    }
    // A path ends where d stops rising: on X's boundary (the rest of the way
    // to it, -sd_x, belongs to the path) or on a ridge inside X \ Y.
    length[c] = next != c ? length[next] : sd_y[c] + (next_to_outside ? -sd_x[c] : 0.0);
  }
  return length;
}

// The two sections' signed distances on one grid covering both, or no
// grid when they do not overlap.
struct Fields {
  ScalarGrid2 a, b;
  bool overlap = false;
};

Fields fields_of(const std::vector<Polygon2>& a, const std::vector<Polygon2>& b,
                 const SweepInterpolationParams& params) {
  if (!(params.grid_mm > 0) || !std::isfinite(params.grid_mm))
    throw InvalidInputError("sweep_interpolate: grid_mm must be finite and > 0");
  Fields f;
  if (a.empty() || b.empty()) return f;
  for (const auto* set : {&a, &b})
    for (const auto& poly : *set)
      if (poly.size() < 3)
        throw InvalidInputError("sweep_interpolate: a polygon has fewer than 3 points");
  Eigen::Vector2d lo = a[0][0], hi = a[0][0];
  for (const auto* set : {&a, &b})
    for (const auto& poly : *set)
      for (const auto& q : poly) {
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
  const double h = params.grid_mm;
  lo -= Eigen::Vector2d::Constant(4 * h);
  hi += Eigen::Vector2d::Constant(4 * h);
  f.a = signed_distance_grid(a, lo, hi, h);
  f.b = signed_distance_grid(b, lo, hi, h);
  for (std::size_t c = 0; c < f.a.values.size() && !f.overlap; ++c)
    f.overlap = f.a.values[c] < 0 && f.b.values[c] < 0;
  return f;
}

}  // namespace

std::vector<std::vector<Polygon2>> sweep_interpolate(const std::vector<Polygon2>& a,
                                                     const std::vector<Polygon2>& b,
                                                     const std::vector<double>& ts,
                                                     const SweepInterpolationParams& params) {
  for (double t : ts)
    if (!(t > 0 && t < 1))
      throw InvalidInputError("sweep_interpolate: fractions must lie in (0, 1)");
  const Fields fields = fields_of(a, b, params);
  if (!fields.overlap) return {};
  const ScalarGrid2& ga = fields.a;
  const ScalarGrid2& gb = fields.b;
  const std::size_t N = ga.values.size();
  const double h = params.grid_mm;
  const auto recede = sweep_lengths(ga, ga.values, gb.values);   // A \ B: kept while d / L <= 1 - t
  const auto advance = sweep_lengths(ga, gb.values, ga.values);  // B \ A: kept while d / L <= t
  std::vector<std::vector<Polygon2>> out;
  out.reserve(ts.size());
  for (double t : ts) {
    ScalarGrid2 f = ga;
    for (std::size_t c = 0; c < N; ++c) {
      const double da = ga.values[c], db = gb.values[c];
      if (da < 0 && db < 0)
        f.values[c] = std::max(da, db);  // the overlap
      else if (da >= 0 && db >= 0)
        f.values[c] = std::min(da, db);  // outside both
      else {
        // d - threshold * L (mm, zero on the moving front), held inside the
        // section's own boundary so that walls keep their sub-cell position.
        const bool in_a = da < 0;
        const double threshold = in_a ? 1 - t : t;
        f.values[c] = std::max(in_a ? db - threshold * recede[c] : da - threshold * advance[c],
                               in_a ? da : db);
      }
    }
    std::vector<Polygon2> polys;
    for (auto& poly : iso_contours(f, 0.0, true, h * h))
      if (signed_area(poly) > 0) polys.push_back(std::move(poly));
    out.push_back(std::move(polys));
  }
  return out;
}

}  // namespace rvbench::recon
