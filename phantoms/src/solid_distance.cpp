// The closest point on a solid's surface: each primitive's foot, kept where
// it lies on the boundary, and the crease samples where primitives meet.
#include <Eigen/SVD>
#include <limits>
#include <nlohmann/json.hpp>

#include "phantoms/solid.h"
#include "rvbench/errors.h"
#include "solid_impl.h"

namespace rvbench::phantoms {
using namespace solid_detail;
using nlohmann::json;

std::vector<Vector3d> Solid::Impl::crease_points() const {
  std::call_once(crease_base->once, [&] {
    // Sample on the untransformed ancestor (its primitives, as they were).
    Impl base;
    base.root = root;
    base.prims = crease_base->prims;
    const double h = crease_base->spacing;
    for (int d = 0; d < 3; ++d) {
      const Vector3d axis = Vector3d::Unit(d);
      const auto bp = breakpoints(base.prims, axis);
      if (bp.size() < 2) continue;
      for (double s = bp.front() + 0.5 * h; s < bp.back(); s += h) {
        const Plane plane = Plane::from_normal(s * axis, axis);
        const auto p2 = base.section_primitives(plane);
        std::vector<std::vector<Arc>> loops;
        base.boundary(p2, loops);
        for (const auto& loop : loops)
          for (const auto& a : loop) {
            const Prim2& P = p2[static_cast<std::size_t>(a.prim)];
            const double t = a.forward ? a.t0 : a.t1;
            const Vector2d w = P.type == Prim2::Ellipse ? P.e.at(t) : Vector2d(P.p + t * P.dir());
            // Arc endpoints are where two primitive boundaries meet: crease points.
            if (loop.size() > 1 || P.type != Prim2::Ellipse)
              crease_base->points.push_back(plane.origin + w.x() * plane.u + w.y() * plane.v);
          }
      }
    }
  });
  std::vector<Vector3d> out;
  out.reserve(crease_base->points.size());
  for (const auto& p : crease_base->points) out.push_back(from_base * p);
  return out;
}

double Solid::crease_spacing_mm() const {
  // Three orthogonal slicing families: along the crease, consecutive samples
  // are at most sqrt(3) h apart in the base frame, so the nearest sample is
  // within sqrt(3)/2 h, scaled by the map's largest stretch.
  Eigen::JacobiSVD<Matrix3d> svd(impl_->from_base.linear());
  return std::sqrt(3.0) / 2.0 * impl_->crease_base->spacing * svd.singularValues()[0];
}

SurfacePoint Solid::closest_surface_point(const Vector3d& x) const {
  const Impl& im = *impl_;
  double best = std::numeric_limits<double>::infinity();
  Vector3d best_point = x;
  for (const auto& q : im.prims) {
    Vector3d foot;
    if (q.kind == Kind::HalfSpace) {
      foot = x - q.n * q.n.dot(x - q.c);
    } else if (q.kind == Kind::Ellipsoid) {
      const Vector3d y = q.R.transpose() * (x - q.c);
      // No point of this surface is nearer than a_min |g(y) - 1|, g(y) =
      // |y / a| (scaling by 1 / a shrinks distances by at most 1 / a_min):
      // when that is no nearer than the best so far, the foot (a bisection
      // to full precision) cannot win and is not computed.
      if (std::isfinite(best) &&
          q.semi.minCoeff() * std::abs(y.cwiseQuotient(q.semi).norm() - 1) >= best)
        continue;
      foot = q.c + q.R * closest_on_axis_aligned<3>(q.semi, y);
    } else {
      const Vector3d d = x - q.c;
      const double along = d.dot(q.axis);
      const Ellipse2& cs = q.cross;
      const Vector2d w(d.dot(q.e1), d.dot(q.e2));
      const Vector2d wl(w.dot(cs.a1) - cs.c.dot(cs.a1), w.dot(cs.a2) - cs.c.dot(cs.a2));
      const Vector2d f = closest_on_axis_aligned<2>(Eigen::Vector2d(cs.ra, cs.rb), wl);
      const Vector2d fw = cs.c + f.x() * cs.a1 + f.y() * cs.a2;
      foot = q.c + fw.x() * q.e1 + fw.y() * q.e2 + along * q.axis;
    }
    // A foot counts when it lies on the solid's boundary (the solid changes
    // across it); that test evaluates the whole CSG tree twice, so it is
    // made only for a foot nearer than the best so far.
    const double dist = (foot - x).norm();
    if (dist >= best) continue;
    const Vector3d nrm = q.outward_normal(foot);
    if (im.inside(foot - kEps * 10 * nrm) != im.inside(foot + kEps * 10 * nrm)) {
      best = dist;
      best_point = foot;
    }
  }
  std::call_once(im.tree_once, [&] {
    im.crease_cloud = std::make_unique<PointCloud3>();
    im.crease_cloud->pts = im.crease_points();
    im.crease_tree = std::make_unique<KdTree>(3, *im.crease_cloud,
                                              nanoflann::KDTreeSingleIndexAdaptorParams(16));
    im.crease_tree->buildIndex();
  });
  if (!im.crease_cloud->pts.empty()) {
    std::size_t idx = 0;
    double d2 = 0;
    nanoflann::KNNResultSet<double> result(1);
    result.init(&idx, &d2);
    // Only a crease point nearer than `best` matters: bound the search there
    // (the tree then prunes at once where the creases are far). The bound is
    // a hair above best^2, so every point with sqrt(d2) < best is found.
    if (std::isfinite(best)) d2 = best * best * (1 + 1e-12) + std::numeric_limits<double>::min();
    im.crease_tree->findNeighbors(result, x.data(), nanoflann::SearchParams());
    if (result.size() > 0 && std::sqrt(d2) < best) {
      best = std::sqrt(d2);
      best_point = im.crease_cloud->pts[idx];
    }
  }
  if (!std::isfinite(best)) throw AlgorithmError("closest_surface_point: no surface point found");
  return {best_point, im.inside(x) ? -best : best};
}

}  // namespace rvbench::phantoms
