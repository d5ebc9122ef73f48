#include "rvbench/polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rvbench/errors.h"

namespace rvbench {
using Eigen::Vector2d;

double signed_area(const Polygon2& p) {
  double a = 0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const auto& u = p[i];
    const auto& v = p[(i + 1) % n];
    a += u.x() * v.y() - u.y() * v.x();
  }
  return 0.5 * a;
}

Vector2d area_centroid(const Polygon2& p) {
  double a = 0;
  Vector2d c(0, 0);
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const auto& u = p[i];
    const auto& v = p[(i + 1) % n];
    const double cr = u.x() * v.y() - u.y() * v.x();
    a += cr;
    c += (u + v) * cr;
  }
  return c / (3 * a);
}

double perimeter(const Polygon2& p) {
  double l = 0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) l += (p[(i + 1) % n] - p[i]).norm();
  return l;
}

bool point_in_polygon(const Vector2d& q, const Polygon2& p) {
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    const auto& a = p[i];
    const auto& b = p[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < edge_crossing_x(a, b, q.y())) in = !in;
  }
  return in;
}

double squared_distance_to_segment(const Vector2d& q, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  return (a + t * ab - q).squaredNorm();
}

double distance_to_boundary(const Vector2d& q, const Polygon2& p) {
  double best = 1e300;
  for (std::size_t i = 0, n = p.size(); i < n; ++i)
    best = std::min(best, squared_distance_to_segment(q, p[i], p[(i + 1) % n]));
  return std::sqrt(best);
}

PolygonClassifier::PolygonClassifier(const Polygon2& poly, double margin)
    : polygon_(&poly), margin_(margin) {
  if (!(margin >= 0)) throw InvalidInputError("polygon classifier: the margin must be >= 0");
  if (poly.size() < 3) throw InvalidInputError("polygon classifier: fewer than 3 points");
  lo_ = Vector2d::Constant(std::numeric_limits<double>::infinity());
  hi_ = -lo_;
  for (const auto& q : poly) {
    lo_ = lo_.cwiseMin(q);
    hi_ = hi_.cwiseMax(q);
  }
  const std::size_t n = poly.size();
  const int bands = std::clamp(static_cast<int>(n / 4), 1, 4096);
  band_mm_ = std::max((hi_.y() - lo_.y() + 2 * margin) / bands, 1e-9);
  auto band_of = [&](double y) {
    return std::clamp(static_cast<int>(std::floor((y - (lo_.y() - margin)) / band_mm_)), 0,
                      bands - 1);
  };
  std::vector<std::pair<int, int>> entries;  // (band, edge)
  for (std::size_t i = 0; i < n; ++i) {
    const double y0 = std::min(poly[i].y(), poly[(i + 1) % n].y()) - margin;
    const double y1 = std::max(poly[i].y(), poly[(i + 1) % n].y()) + margin;
    for (int k = band_of(y0); k <= band_of(y1); ++k) entries.emplace_back(k, static_cast<int>(i));
  }
  std::sort(entries.begin(), entries.end());
  start_.assign(static_cast<std::size_t>(bands) + 1, 0);
  for (const auto& e : entries) ++start_[static_cast<std::size_t>(e.first) + 1];
  for (int k = 0; k < bands; ++k)
    start_[static_cast<std::size_t>(k) + 1] += start_[static_cast<std::size_t>(k)];
  edges_.reserve(entries.size());
  for (const auto& e : entries) edges_.push_back(e.second);
}

int PolygonClassifier::classify(const Vector2d& q) const {
  const double m = margin_;
  if (q.x() < lo_.x() - m || q.y() < lo_.y() - m || q.x() > hi_.x() + m || q.y() > hi_.y() + m)
    return -1;
  const Polygon2& p = *polygon_;
  const std::size_t n = p.size();
  const int bands = static_cast<int>(start_.size()) - 1;
  const int k =
      std::clamp(static_cast<int>(std::floor((q.y() - (lo_.y() - m)) / band_mm_)), 0, bands - 1);
  const double m2 = m * m;
  bool in = false;
  for (int e = start_[static_cast<std::size_t>(k)]; e < start_[static_cast<std::size_t>(k) + 1];
       ++e) {
    const std::size_t i = static_cast<std::size_t>(edges_[static_cast<std::size_t>(e)]);
    // The same edge orientation and crossing rule as point_in_polygon.
    const Vector2d& a = p[(i + 1) % n];
    const Vector2d& b = p[i];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
    // The distance test only where q is within the margin of the edge's box
    // (with a relative slack far above the test's rounding, so that no
    // answer changes): most edges of a band are well to one side.
    const double slack = m * (1 + 1e-9) + 1e-12;
    if (m > 0 && q.x() > std::min(a.x(), b.x()) - slack && q.x() < std::max(a.x(), b.x()) + slack &&
        q.y() > std::min(a.y(), b.y()) - slack && q.y() < std::max(a.y(), b.y()) + slack) {
      const Vector2d ab = b - a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      if ((a + t * ab - q).squaredNorm() < m2) return 0;
    }
  }
  return in ? 1 : -1;
}

namespace {
double orient(const Vector2d& a, const Vector2d& b, const Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}
bool segments_cross(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
               o4 = orient(c, d, b);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)) && o1 != 0 && o2 != 0 && o3 != 0 &&
         o4 != 0;
}
}  // namespace

std::pair<int, int> find_self_intersection(const Polygon2& p) {
  const int n = static_cast<int>(p.size());
  auto crossing = [&](int i, int j) {  // i < j
    if (j == i + 1 || (i == 0 && j == n - 1))
      return false;  // adjacent (through the closing edge too)
    const Vector2d a = p[static_cast<std::size_t>(i)], b = p[static_cast<std::size_t>((i + 1) % n)];
    const Vector2d c = p[static_cast<std::size_t>(j)], d = p[static_cast<std::size_t>((j + 1) % n)];
    const Vector2d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    if (std::max(c.x(), d.x()) < lo.x() || std::min(c.x(), d.x()) > hi.x() ||
        std::max(c.y(), d.y()) < lo.y() || std::min(c.y(), d.y()) > hi.y())
      return false;
    return segments_cross(a, b, c, d);
  };
  std::pair<int, int> first{-1, -1};
  const bool finite =
      std::all_of(p.begin(), p.end(), [](const Vector2d& q) { return q.allFinite(); });
  if (!finite) {  // no ordering to sweep in: every pair
    for (int i = 0; i < n && first.first < 0; ++i)
      for (int j = i + 2; j < n; ++j)
        if (crossing(i, j)) {
          first = {i, j};
          break;
        }
    return first;
  }
  // Sweep over x: edges sorted by their smallest x, each compared with the
  // edges that start before it ends. Every crossing pair is met; the
  // smallest (i, j) is returned, as a scan of all pairs in order would.
  std::vector<int> order(static_cast<std::size_t>(n));
  std::vector<double> x_lo(static_cast<std::size_t>(n)), x_hi(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double x0 = p[static_cast<std::size_t>(i)].x(),
                 x1 = p[static_cast<std::size_t>((i + 1) % n)].x();
    x_lo[static_cast<std::size_t>(i)] = std::min(x0, x1);
    x_hi[static_cast<std::size_t>(i)] = std::max(x0, x1);
    order[static_cast<std::size_t>(i)] = i;
  }
  std::sort(order.begin(), order.end(), [&](int u, int v) {
    return x_lo[static_cast<std::size_t>(u)] != x_lo[static_cast<std::size_t>(v)]
               ? x_lo[static_cast<std::size_t>(u)] < x_lo[static_cast<std::size_t>(v)]
               : u < v;
  });
  for (std::size_t a = 0; a < order.size(); ++a) {
    const int e = order[a];
    for (std::size_t b = a + 1; b < order.size() && x_lo[static_cast<std::size_t>(order[b])] <=
                                                        x_hi[static_cast<std::size_t>(e)];
         ++b) {
      const int i = std::min(e, order[b]), j = std::max(e, order[b]);
      if (first.first >= 0 && std::pair{i, j} >= first) continue;
      if (crossing(i, j)) first = {i, j};
    }
  }
  return first;
}

Polygon2 remove_duplicate_points(const Polygon2& p, double tol) {
  Polygon2 out;
  for (const auto& q : p)
    if (out.empty() || (q - out.back()).norm() > tol) out.push_back(q);
  while (out.size() > 1 && (out.front() - out.back()).norm() <= tol) out.pop_back();
  return out;
}

Polygon2 resample_count(const Polygon2& p, int count, double start_fraction) {
  const std::size_t n = p.size();
  std::vector<double> arc(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) arc[i + 1] = arc[i] + (p[(i + 1) % n] - p[i]).norm();
  const double total = arc[n];
  Polygon2 out;
  out.reserve(static_cast<std::size_t>(count));
  std::size_t seg = 0;
  double start = start_fraction - std::floor(start_fraction);
  for (int k = 0; k < count; ++k) {
    double s = (start + static_cast<double>(k) / count) * total;
    if (s >= total) s -= total;
    if (k == 0 || s < arc[seg]) seg = 0;
    while (seg + 1 < n && arc[seg + 1] <= s) ++seg;
    const double len = arc[seg + 1] - arc[seg];
    const double t = len > 0 ? (s - arc[seg]) / len : 0.0;
    out.push_back(p[seg] + t * (p[(seg + 1) % n] - p[seg]));
  }
  return out;
}

Polygon2 resample_spacing(const Polygon2& p, double spacing) {
  const int count = std::max(8, static_cast<int>(std::lround(perimeter(p) / spacing)));
  return resample_count(p, count, 0.0);
}

bool regions_overlap(const Polygon2& a, const Polygon2& b) {
  if (point_in_polygon(a.front(), b) || point_in_polygon(b.front(), a)) return true;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      if (segments_cross(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
  return false;
}

}  // namespace rvbench
