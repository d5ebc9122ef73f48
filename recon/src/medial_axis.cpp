#include "recon/medial_axis.h"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>

#include "metrics/errors.h"

namespace rvbench::recon {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel>;
}  // namespace

std::vector<MedialPoint> medial_axis(const Polygon2& polygon, double spacing, double prune_fraction) {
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
  if (out.empty()) throw AlgorithmError("medial_axis: no inner Voronoi vertex (degenerate contour)");
  return out;
}

MedialPoint medial_pole(const std::vector<MedialPoint>& axis) {
  if (axis.empty()) throw InvalidInputError("medial_pole: empty medial axis");
  return *std::max_element(axis.begin(), axis.end(),
                           [](const MedialPoint& a, const MedialPoint& b) { return a.radius_mm < b.radius_mm; });
}

}  // namespace rvbench::recon
