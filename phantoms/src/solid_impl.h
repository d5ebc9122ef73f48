#pragma once
// The parts of phantoms/src/solid*.cpp share: quadric and half-space
// primitives, the CSG tree, their 2D sections and Solid's implementation.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <mutex>
#include <nanoflann.hpp>
#include <numbers>
#include <vector>

#include "phantoms/solid.h"

namespace rvbench::phantoms {
namespace solid_detail {
using Eigen::Matrix2d;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;
constexpr double kEps = 1e-7;  // mm, offset for side tests across a boundary arc

enum class Kind { Ellipsoid, Cylinder, HalfSpace };

struct Ellipse2 {
  Vector2d c{0, 0}, a1{1, 0}, a2{0, 1};
  double ra = 1, rb = 1;
  Vector2d at(double t) const { return c + ra * std::cos(t) * a1 + rb * std::sin(t) * a2; }
  Vector2d local(const Vector2d& w) const {
    const Vector2d d = w - c;
    return {d.dot(a1) / ra, d.dot(a2) / rb};
  }
  double value(const Vector2d& w) const { return local(w).squaredNorm() - 1.0; }
  Vector2d outward(const Vector2d& w) const {
    const Vector2d l = local(w);
    return (l.x() / ra * a1 + l.y() / rb * a2).normalized();
  }
};

struct Primitive {
  Kind kind = Kind::HalfSpace;
  Vector3d c{0, 0, 0};
  Matrix3d M = Matrix3d::Identity();
  Matrix3d Minv = Matrix3d::Identity();
  Vector3d n{0, 0, 1};
  // Derived: ellipsoid principal frame; cylinder axis and cross-section.
  Matrix3d R = Matrix3d::Identity();
  Vector3d semi{1, 1, 1};
  Vector3d axis{0, 0, 1}, e1{1, 0, 0}, e2{0, 1, 0};
  Ellipse2 cross;  ///< Cylinder: the section perpendicular to the axis through c, in (e1, e2).

  bool inside(const Vector3d& x) const { return value(x) <= 0; }
  double value(const Vector3d& x) const {
    switch (kind) {
      case Kind::Ellipsoid:
        return (Minv * (x - c)).squaredNorm() - 1.0;
      case Kind::Cylinder:
        return (Minv * (x - c)).head<2>().squaredNorm() - 1.0;
      case Kind::HalfSpace:
        return n.dot(x - c);
    }
    return 1;
  }
  Vector3d outward_normal(const Vector3d& x) const {
    switch (kind) {
      case Kind::Ellipsoid:
        return (Minv.transpose() * (Minv * (x - c))).normalized();
      case Kind::Cylinder: {
        Vector3d y = Minv * (x - c);
        y.z() = 0;
        return (Minv.transpose() * y).normalized();
      }
      case Kind::HalfSpace:
        return n;
    }
    return n;
  }
};

/// Closest point on an axis-aligned ellipse/ellipsoid surface with semi-axes
/// e (any dimension) to y, by bisection on Eberly's monotone function.
template <int D>
Eigen::Matrix<double, D, 1> closest_on_axis_aligned(const Eigen::Matrix<double, D, 1>& e,
                                                    const Eigen::Matrix<double, D, 1>& y_in) {
  using V = Eigen::Matrix<double, D, 1>;
  const double scale = e.maxCoeff();
  V sign, y;
  bool nudged = false;
  for (int i = 0; i < D; ++i) {
    sign[i] = y_in[i] < 0 ? -1.0 : 1.0;
    // Points exactly on a symmetry plane are nudged by 1e-12 of the size: the
    // closest point is continuous there, so the nudge changes it negligibly.
    nudged = nudged || std::abs(y_in[i]) < 1e-12 * scale;
    y[i] = std::max(std::abs(y_in[i]), 1e-12 * scale);
  }
  const double emin2 = e.minCoeff() * e.minCoeff();
  auto F = [&](double t) {
    double s = 0;
    for (int i = 0; i < D; ++i) {
      const double r = e[i] * y[i] / (t + e[i] * e[i]);
      s += r * r;
    }
    return s - 1.0;
  };
  double lo = -emin2, hi = std::max(scale * y.norm(), 1e-12);
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (F(mid) > 0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  V x;
  for (int i = 0; i < D; ++i) x[i] = sign[i] * e[i] * e[i] * y[i] / (t + e[i] * e[i]);
  // A nudged coordinate on the shortest axis puts the root t within about
  // 1e-9 of -emin2, where doubles resolve t + emin2 only to a relative 1e-4:
  // the foot then lies micrometres off the surface (1.2 um at the centre of
  // a 20 x 30 x 45 mm ellipsoid, where the caller's boundary test, 1e-6 mm
  // to each side, rejected it and no surface point was found). Scaled onto the
  // surface it is exact to rounding and moves along it by as little; a
  // point that needed no nudge keeps its full-precision foot as it was.
  if (nudged) x /= x.cwiseQuotient(e).norm();
  return x;
}

struct Node {
  enum Op { Leaf, And, Or, Minus } op = Leaf;
  int prim = -1;
  std::shared_ptr<const Node> a, b;
};

/// A copy of the tree with every primitive index shifted by `offset`.
std::shared_ptr<const Node> offset_tree(const std::shared_ptr<const Node>& n, int offset);

template <class InsideFn>
bool eval(const Node& n, const InsideFn& in) {
  switch (n.op) {
    case Node::Leaf:
      return in(n.prim);
    case Node::And:
      return eval(*n.a, in) && eval(*n.b, in);
    case Node::Or:
      return eval(*n.a, in) || eval(*n.b, in);
    case Node::Minus:
      return eval(*n.a, in) && !eval(*n.b, in);
  }
  return false;
}

template <class ValueFn>
double eval_value(const Node& n, const ValueFn& value) {
  switch (n.op) {
    case Node::Leaf:
      return value(n.prim);
    case Node::And:
      return std::max(eval_value(*n.a, value), eval_value(*n.b, value));
    case Node::Or:
      return std::min(eval_value(*n.a, value), eval_value(*n.b, value));
    case Node::Minus:
      return std::max(eval_value(*n.a, value), -eval_value(*n.b, value));
  }
  return 1;
}

// 2D section primitive.
struct Prim2 {
  enum Type { Ellipse, Line, Empty, Full } type = Empty;
  Ellipse2 e;
  Vector2d p{0, 0}, n{0, 1};  // half-plane n.(w - p) <= 0
  Vector2d dir() const { return {-n.y(), n.x()}; }
  bool inside(const Vector2d& w) const {
    switch (type) {
      case Ellipse:
        return e.value(w) <= 0;
      case Line:
        return n.dot(w - p) <= 0;
      case Empty:
        return false;
      case Full:
        return true;
    }
    return false;
  }
};

/// Section of a quadric { |P Minv (x - c)|^2 <= 1 } by x = o + U w.
Prim2 quadric_section(const Primitive& q, const Vector3d& o, const Eigen::Matrix<double, 3, 2>& U);
/// The derived fields (inverse, principal frame, axis, cross-section).
void finish_primitive(Primitive& p);

struct Arc {
  int prim;
  double t0, t1;  // parameter range, t0 < t1
  bool forward;
};

struct PointCloud3 {
  std::vector<Vector3d> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud3>,
                                        PointCloud3, 3>;

/// Where the sections of `prims` along `axis` start, end or change: the
/// quadrics' extents and those of their intersections with the half-spaces'
/// planes, sorted, within 1e-9 mm merged.
std::vector<double> breakpoints(const std::vector<Primitive>& prims, const Vector3d& axis);

}  // namespace solid_detail

struct Solid::Impl {
  using Primitive = solid_detail::Primitive;
  using Node = solid_detail::Node;
  using Prim2 = solid_detail::Prim2;
  using Arc = solid_detail::Arc;
  using Vector2d = Eigen::Vector2d;
  using Vector3d = Eigen::Vector3d;
  using PointCloud3 = solid_detail::PointCloud3;
  using KdTree = solid_detail::KdTree;

  std::vector<Primitive> prims;
  std::shared_ptr<const Node> root;

  // Crease samples are computed once on the untransformed ancestor, whose
  // primitives are kept here, and mapped: every transformed copy gets the
  // same samples, whichever asks first.
  struct CreaseBase {
    explicit CreaseBase(std::vector<Primitive> p) : prims(std::move(p)) {}
    const std::vector<Primitive> prims;
    std::once_flag once;
    std::vector<Vector3d> points;
    double spacing = 0.15;
  };
  std::shared_ptr<CreaseBase> crease_base;
  Eigen::Affine3d from_base = Eigen::Affine3d::Identity();
  mutable std::once_flag tree_once;
  mutable std::unique_ptr<PointCloud3> crease_cloud;
  mutable std::unique_ptr<KdTree> crease_tree;

  bool inside(const Vector3d& x) const {
    return eval(*root, [&](int i) { return prims[static_cast<std::size_t>(i)].inside(x); });
  }
  double implicit(const Vector3d& x) const {
    return eval_value(*root, [&](int i) { return prims[static_cast<std::size_t>(i)].value(x); });
  }

  struct Section2 {
    std::vector<Prim2> p2;
    std::vector<std::vector<Vector2d>> loops;  // filled by boundary()
    std::vector<double> areas;
  };

  std::vector<Prim2> section_primitives(const Plane& plane) const;
  /// The boundary arcs of the 2D region of `p2`, chained into loops.
  void boundary(const std::vector<Prim2>& p2, std::vector<std::vector<Arc>>& loops_out) const;
  /// The signed area (mm^2) between an arc and the section's origin.
  double arc_area(const std::vector<Prim2>& p2, const Arc& a) const;
  double section_area(const Plane& plane) const;
  /// Which primitives' arcs bound the section, in order: changes exactly
  /// where the section's topology changes (kinks of the area function).
  std::vector<int> signature(const Plane& plane) const;
  std::vector<Vector3d> crease_points() const;
};

}  // namespace rvbench::phantoms
