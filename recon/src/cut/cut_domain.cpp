#include "cut/cut_domain.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace rvbench::recon {
using Eigen::Vector3d;

CutDomain make_cut_domain(const DensePointSet& ps, const GraphCutParams& params) {
  // Merge near-duplicate points (keeping the first, which carries the plane tag).
  CutDomain domain;
  std::vector<Vector3d>& pts = domain.points;
  std::vector<int>& plane = domain.plane;
  {
    // A point is dropped when an earlier kept point lies within the
    // tolerance. Such pairs are found by a sweep along a direction that no
    // axis or slice plane shares (points of one slice can share an x, never
    // a projection on it; near-duplicates are rare, and a hash grid of the
    // points took 7 ms of a 10k-point frame), then decided in input order:
    // whether a point is kept depends only on pairs with earlier points,
    // which are decided before it.
    const double tol = params.merge_tolerance_mm;
    const std::size_t n = ps.points.size();
    const Vector3d sweep = Vector3d(1, std::sqrt(2.0), std::sqrt(3.0)).normalized();
    std::vector<double> key(n, 0.0);
    std::vector<std::uint32_t> order;
    order.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      if (ps.points[i].allFinite()) {  // others are kept: the Delaunay step names them
        key[i] = sweep.dot(ps.points[i]);
        order.push_back(static_cast<std::uint32_t>(i));
      }
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return key[a] < key[b] || (key[a] == key[b] && a < b);
    });
    std::vector<std::pair<std::uint32_t, std::uint32_t>> close;  // (later, earlier) in input order
    const double window =
        tol + 1e-9;  // the projections' rounding must not hide a pair; the distance decides
    for (std::size_t a = 0; a < order.size(); ++a)
      for (std::size_t b = a + 1; b < order.size() && key[order[b]] - key[order[a]] < window; ++b)
        if ((ps.points[order[a]] - ps.points[order[b]]).norm() < tol)
          close.emplace_back(std::max(order[a], order[b]), std::min(order[a], order[b]));
    std::sort(close.begin(), close.end());
    std::vector<std::uint8_t> kept(n, 1);
    for (const auto& [later, earlier] : close)
      if (kept[earlier]) kept[later] = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!kept[i]) continue;
      pts.push_back(ps.points[i]);
      plane.push_back(ps.plane_of_point[i]);
    }
  }
  domain.data_count = pts.size();
  // Padded box, in the stack frame so it hugs the stack.
  Eigen::Matrix3d frame;
  frame.col(0) = ps.u;
  frame.col(1) = ps.v;
  frame.col(2) = ps.normal;
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  for (const auto& p : pts) {
    const Vector3d q = frame.transpose() * (p - ps.origin);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  lo -= Vector3d::Constant(params.box_padding_mm);
  hi += Vector3d::Constant(params.box_padding_mm);
  constexpr int kBoxGrid = 4;
  for (int i = 0; i <= kBoxGrid; ++i)
    for (int j = 0; j <= kBoxGrid; ++j)
      for (int k = 0; k <= kBoxGrid; ++k) {
        if (i != 0 && i != kBoxGrid && j != 0 && j != kBoxGrid && k != 0 && k != kBoxGrid) continue;
        const Vector3d q = lo + (hi - lo).cwiseProduct(Vector3d(i, j, k) / kBoxGrid);
        pts.push_back(ps.origin + frame * q);
        plane.push_back(kBoxPointPlane);
      }

  return domain;
}

}  // namespace rvbench::recon
