#pragma once
// The cut stages' shared input: an L-shaped prism, 24 mm long, contoured on
// four slices 8 mm apart and interpolated without extrapolation, so that
// the region the constraints describe is exactly the prism: in the stack
// frame (x, y in the slices, z along the normal) the union of
// [-10, 10] x [-10, -2] and [-10, -2] x [-10, 10], for z in [0, 24]. It is
// not convex: tets in its notch have all their corners on the contours.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "cut/cut_domain.h"
#include "cut/delaunay.h"
#include "points/point_set.h"
#include "stack/stack.h"

namespace rvbench::test_support {

struct PrismCut {
  recon::DensePointSet points;
  recon::CutDomain domain;
  recon::TetMesh mesh;
};

inline const PrismCut& prism_cut() {
  static const PrismCut c = [] {
    Frame f;
    for (int k = 0; k < 4; ++k) {
      Slice s;
      s.id = std::string("s").append(std::to_string(k));
      s.geometry.image_position_patient = {-10, -10, 8.0 * k};
      // The L's outline sampled every 0.5 px, as drawn contours are dense.
      const Eigen::Vector2d corners[] = {{0, 0}, {20, 0}, {20, 8}, {8, 8}, {8, 20}, {0, 20}};
      Contour contour{"RV", {}};
      for (int e = 0; e < 6; ++e) {
        const Eigen::Vector2d a = corners[e], b = corners[(e + 1) % 6];
        const int n = static_cast<int>(std::lround(2 * (b - a).norm()));
        for (int q = 0; q < n; ++q) contour.points_px.push_back(a + (b - a) * q / n);
      }
      s.contours.push_back(contour);
      f.slices.push_back(s);
    }
    const recon::ContourStack stack =
        recon::build_stack(f, recon::StructureGroup{"RV", {"RV"}}, "prism");
    recon::PointSetParams pp;
    pp.extrapolate = false;
    PrismCut out;
    out.points = recon::build_point_set(stack, pp);
    out.domain = recon::make_cut_domain(out.points, recon::GraphCutParams{});
    out.mesh = recon::delaunay_tetrahedralize(out.domain.points, recon::DelaunayBackend::TetGen);
    return out;
  }();
  return c;
}

/// Centroid of tet t of the prism's mesh.
inline Eigen::Vector3d tet_centroid(const PrismCut& c, std::size_t t) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int v : c.mesh.tets[t]) x += 0.25 * c.domain.points[static_cast<std::size_t>(v)];
  return x;
}

/// Distance (mm) from x to the prism, 0 inside (x in the stack frame,
/// which is patient space here).
inline double outside_prism_mm(const Eigen::Vector3d& x) {
  auto to_box = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return (x - x.cwiseMax(lo).cwiseMin(hi)).norm();
  };
  return std::min(to_box({-10, -10, 0}, {10, -2, 24}), to_box({-10, -10, 0}, {-2, 10, 24}));
}

/// Distance (mm) from x to the outside of the prism, 0 outside.
inline double inside_prism_mm(const Eigen::Vector3d& x) {
  if (outside_prism_mm(x) > 0) return 0;
  auto depth = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return std::max(0.0, ((x - lo).cwiseMin(hi - x)).minCoeff());
  };
  return std::max(depth({-10, -10, 0}, {10, -2, 24}), depth({-10, -10, 0}, {-2, 10, 24}));
}

}  // namespace rvbench::test_support
