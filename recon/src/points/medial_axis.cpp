#include "points/medial_axis.h"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>
#include <numeric>

#include "rvbench/errors.h"

namespace rvbench::recon {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel>;
}  // namespace

std::vector<MedialPoint> medial_axis(const Polygon2& polygon, double spacing,
                                     double prune_fraction) {
  if (polygon.size() < 3 || std::abs(signed_area(polygon)) <= 0)
    throw InvalidInputError("medial_axis: the polygon needs at least 3 points and a non-zero area");
  const Polygon2 samples = resample_spacing(polygon, spacing);
  std::vector<Kernel::Point_2> pts;
  pts.reserve(samples.size());
  for (const auto& p : samples) pts.emplace_back(p.x(), p.y());
  Delaunay dt(pts.begin(), pts.end());
  std::vector<MedialPoint> out;
  double rmax = 0;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    const auto c = dt.circumcenter(f);
    const Eigen::Vector2d q(c.x(), c.y());
    if (!point_in_polygon(q, polygon)) continue;
    const double r = std::sqrt(CGAL::squared_distance(c, f->vertex(0)->point()));
    out.push_back({q, r});
    rmax = std::max(rmax, r);
  }
  std::erase_if(out, [&](const MedialPoint& m) { return m.radius_mm < prune_fraction * rmax; });
  if (out.empty())
    throw AlgorithmError("medial_axis: no inner Voronoi vertex (degenerate contour)");
  return out;
}

MedialPoint medial_pole(const std::vector<MedialPoint>& axis) {
  if (axis.empty()) throw InvalidInputError("medial_pole: empty medial axis");
  return *std::max_element(
      axis.begin(), axis.end(),
      [](const MedialPoint& a, const MedialPoint& b) { return a.radius_mm < b.radius_mm; });
}

Eigen::Vector2d medial_tip_centre(const std::vector<MedialPoint>& axis, double tip_fraction,
                                  double link_mm) {
  if (axis.empty()) throw InvalidInputError("medial_tip_centre: empty medial axis");
  if (!(tip_fraction > 0 && tip_fraction <= 1))
    throw InvalidInputError("medial_tip_centre: tip_fraction must lie in (0, 1]");
  if (!(link_mm > 0)) throw InvalidInputError("medial_tip_centre: link_mm must be > 0");
  const MedialPoint pole = medial_pole(axis);
  std::vector<Eigen::Vector2d> thin;
  for (const auto& m : axis)
    if (m.radius_mm < tip_fraction * pole.radius_mm) thin.push_back(m.point);
  if (thin.empty()) return pole.point;
  // Single-linkage clusters (a few hundred points at most).
  std::vector<int> cluster(thin.size(), -1);
  std::vector<Eigen::Vector2d> sum;
  std::vector<int> count;
  for (std::size_t s = 0; s < thin.size(); ++s) {
    if (cluster[s] >= 0) continue;
    const int c = static_cast<int>(sum.size());
    sum.emplace_back(Eigen::Vector2d::Zero());
    count.push_back(0);
    std::vector<std::size_t> todo{s};
    cluster[s] = c;
    while (!todo.empty()) {
      const std::size_t a = todo.back();
      todo.pop_back();
      sum[static_cast<std::size_t>(c)] += thin[a];
      ++count[static_cast<std::size_t>(c)];
      for (std::size_t b = 0; b < thin.size(); ++b)
        if (cluster[b] < 0 && (thin[b] - thin[a]).norm() <= link_mm) {
          cluster[b] = c;
          todo.push_back(b);
        }
    }
  }
  std::vector<std::size_t> order(sum.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Largest first; ties by first appearance, so the result is deterministic.
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return count[a] > count[b]; });
  const Eigen::Vector2d first = sum[order[0]] / count[order[0]];
  if (order.size() == 1) return first;
  return 0.5 * (first + sum[order[1]] / count[order[1]]);
}

double medial_elongation(const std::vector<MedialPoint>& axis) {
  if (axis.empty()) throw InvalidInputError("medial_elongation: empty medial axis");
  double extent2 = 0;
  for (std::size_t i = 0; i < axis.size(); ++i)
    for (std::size_t j = i + 1; j < axis.size(); ++j)
      extent2 = std::max(extent2, (axis[i].point - axis[j].point).squaredNorm());
  const double rmax = medial_pole(axis).radius_mm;
  return rmax > 0 ? std::sqrt(extent2) / rmax : 0.0;
}

}  // namespace rvbench::recon
