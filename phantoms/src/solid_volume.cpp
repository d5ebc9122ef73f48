// Volumes and extents of a solid: its section areas integrated along an
// axis, piece by piece between the section's topology events.
#include <algorithm>
#include <boost/math/quadrature/tanh_sinh.hpp>
#include <nlohmann/json.hpp>

#include "phantoms/solid.h"
#include "rvbench/errors.h"
#include "solid_impl.h"

namespace rvbench::phantoms {
using namespace solid_detail;
using nlohmann::json;

std::vector<double> solid_detail::breakpoints(const std::vector<Primitive>& prims,
                                              const Vector3d& axis) {
  std::vector<double> bp;
  for (const auto& q : prims) {
    if (q.kind == Kind::Ellipsoid) {
      const double half = (q.M.transpose() * axis).norm();
      bp.push_back(q.c.dot(axis) - half);
      bp.push_back(q.c.dot(axis) + half);
    }
  }
  // Plane-quadric intersection ellipses: where a cut starts or ends.
  for (const auto& h : prims) {
    if (h.kind != Kind::HalfSpace) continue;
    const Plane plane = Plane::from_normal(h.c, h.n);
    Eigen::Matrix<double, 3, 2> U;
    U.col(0) = plane.u;
    U.col(1) = plane.v;
    for (const auto& q : prims) {
      if (q.kind == Kind::HalfSpace) continue;
      Prim2 e;
      try {
        e = quadric_section(q, plane.origin, U);
      } catch (const InvalidInputError&) {
        continue;
      }
      if (e.type != Prim2::Ellipse) continue;
      const Vector3d c3 = plane.origin + U * e.e.c;
      const Vector3d A1 = U * e.e.a1 * e.e.ra, A2 = U * e.e.a2 * e.e.rb;
      const double half = std::hypot(A1.dot(axis), A2.dot(axis));
      bp.push_back(c3.dot(axis) - half);
      bp.push_back(c3.dot(axis) + half);
    }
  }
  std::sort(bp.begin(), bp.end());
  bp.erase(
      std::unique(bp.begin(), bp.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
      bp.end());
  return bp;
}
double Solid::volume_ml(const Vector3d& axis_in) const {
  const Vector3d axis = axis_in.normalized();
  auto bp = breakpoints(impl_->prims, axis);
  if (bp.size() < 2) throw InvalidInputError("volume: the solid is unbounded along the axis");
  auto plane_at = [&](double s) { return Plane::from_normal(s * axis, axis); };
  auto area = [&](double s) { return impl_->section_area(plane_at(s)); };
  // Topology events of the section (where arcs appear or vanish) are kinks
  // of A(s) with square-root behaviour: locate them by scanning the arc
  // signature and bisecting, so each quadrature piece is smooth inside.
  const double lo = bp.front(), hi = bp.back();
  constexpr int kScan = 600;
  std::vector<double> events;
  auto sig_prev = impl_->signature(plane_at(lo));
  double s_prev = lo;
  for (int k = 1; k <= kScan; ++k) {
    const double s = lo + (hi - lo) * k / kScan;
    auto sig = impl_->signature(plane_at(s));
    if (sig != sig_prev) {
      double a = s_prev, b = s;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (a + b);
        (impl_->signature(plane_at(mid)) == sig_prev ? a : b) = mid;
      }
      events.push_back(0.5 * (a + b));
    }
    sig_prev = std::move(sig);
    s_prev = s;
  }
  bp.insert(bp.end(), events.begin(), events.end());
  std::sort(bp.begin(), bp.end());
  // Breakpoints closer than 1e-6 mm are merged: a piece that thin only costs
  // evaluations (tanh-sinh copes with a kink that close to an end).
  bp.erase(
      std::unique(bp.begin(), bp.end(), [](double a, double b) { return std::abs(a - b) < 1e-6; }),
      bp.end());
  // Tanh-sinh: exponential convergence on pieces with endpoint singularities.
  boost::math::quadrature::tanh_sinh<double> integrator(12);
  double total = 0;
  for (std::size_t k = 0; k + 1 < bp.size(); ++k) {
    total += integrator.integrate(area, bp[k], bp[k + 1], 1e-13);
  }
  return total / 1000.0;
}

std::pair<double, double> Solid::extent_along(const Vector3d& axis_in) const {
  const Vector3d axis = axis_in.normalized();
  const auto bp = breakpoints(impl_->prims, axis);
  if (bp.size() < 2) throw InvalidInputError("extent: the solid is unbounded along the axis");
  auto area = [&](double s) { return impl_->section_area(Plane::from_normal(s * axis, axis)); };
  const double lo = bp.front(), hi = bp.back();
  constexpr int kSteps = 2000;
  // The first and the last of the kSteps + 1 samples with a section, found
  // from either end (the same two as a full scan, in a few evaluations).
  auto has_section = [&](int k) { return area(lo + (hi - lo) * k / kSteps) > 1e-9; };
  int first = 0;
  while (first <= kSteps && !has_section(first)) ++first;
  if (first > kSteps) throw InvalidInputError("extent: the solid is empty");
  int last = kSteps;
  while (last > first && !has_section(last)) --last;
  auto refine = [&](double outside, double inside_s) {
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (outside + inside_s);
      (area(mid) > 1e-9 ? inside_s : outside) = mid;
    }
    return 0.5 * (outside + inside_s);
  };
  const double step = (hi - lo) / kSteps;
  const double smin = first == 0 ? lo : refine(lo + (first - 1) * step, lo + first * step);
  const double smax = last == kSteps ? hi : refine(lo + (last + 1) * step, lo + last * step);
  return {smin, smax};
}

std::pair<Vector3d, Vector3d> Solid::bounds() const {
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  for (int d = 0; d < 3; ++d) {
    const auto [a, b] = extent_along(Vector3d::Unit(d));
    lo[d] = a;
    hi[d] = b;
  }
  return {lo, hi};
}

}  // namespace rvbench::phantoms
