// CSG solids of quadrics and half-spaces with exact sections and distances.
#include "phantoms/solid.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/quadrature/tanh_sinh.hpp>
#include <cmath>
#include <mutex>
#include <nanoflann.hpp>
#include <nlohmann/json.hpp>
#include <numbers>

#include "rvbench/errors.h"

namespace rvbench::phantoms {
using Eigen::Matrix2d;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using nlohmann::json;

Plane Plane::from_normal(const Vector3d& origin, const Vector3d& normal) {
  Plane p;
  p.origin = origin;
  p.normal = normal.normalized();
  // Deterministic in-plane axes: u from the world axis least aligned with n.
  Vector3d helper = std::abs(p.normal.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  p.u = (helper - helper.dot(p.normal) * p.normal).normalized();
  p.v = p.normal.cross(p.u);
  return p;
}

namespace {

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

std::shared_ptr<const Node> offset_tree(const std::shared_ptr<const Node>& n, int offset) {
  auto copy = std::make_shared<Node>(*n);
  if (n->op == Node::Leaf) {
    copy->prim += offset;
  } else {
    copy->a = offset_tree(n->a, offset);
    copy->b = offset_tree(n->b, offset);
  }
  return copy;
}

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

// Section of a quadric { |P Minv (x - c)|^2 <= 1 } by x = o + U w.
Prim2 quadric_section(const Primitive& q, const Vector3d& o, const Eigen::Matrix<double, 3, 2>& U) {
  const int rows = q.kind == Kind::Ellipsoid ? 3 : 2;
  const Eigen::MatrixXd Minv = q.Minv.topRows(rows);
  const Eigen::VectorXd a = Minv * (o - q.c);
  const Eigen::MatrixXd B = Minv * U;
  const Matrix2d G = B.transpose() * B;
  const Vector2d g = B.transpose() * a;
  const double h = a.squaredNorm() - 1.0;
  Prim2 out;
  const double det = G.determinant();
  if (det <= 1e-14 * G.squaredNorm())
    throw InvalidInputError(
        "section plane is parallel to a cylinder axis: the section is unbounded");
  const Vector2d w0 = -G.ldlt().solve(g);
  const double r2 = g.dot(-w0) - h;  // g^T G^-1 g - h
  if (r2 <= 0) return out;           // Empty
  Eigen::SelfAdjointEigenSolver<Matrix2d> eig(G);
  out.type = Prim2::Ellipse;
  out.e.c = w0;
  out.e.a1 = eig.eigenvectors().col(0).normalized();
  out.e.a2 = Vector2d(-out.e.a1.y(), out.e.a1.x());
  out.e.ra = std::sqrt(r2 / eig.eigenvalues()[0]);
  out.e.rb = std::sqrt(r2 / eig.eigenvalues()[1]);
  return out;
}

void finish_primitive(Primitive& p) {
  if (p.kind == Kind::HalfSpace) {
    p.n.normalize();
    return;
  }
  p.Minv = p.M.inverse();
  if (p.kind == Kind::Ellipsoid) {
    Eigen::JacobiSVD<Matrix3d> svd(p.M, Eigen::ComputeFullU);
    p.R = svd.matrixU();
    p.semi = svd.singularValues();
  } else {
    p.axis = p.M.col(2).normalized();
    Vector3d helper = std::abs(p.axis.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
    p.e1 = (helper - helper.dot(p.axis) * p.axis).normalized();
    p.e2 = p.axis.cross(p.e1);
    // The cross-section through the centre, perpendicular to the axis: the
    // same for every closest-point query, so computed once here.
    const Eigen::Matrix<double, 3, 2> U = (Eigen::Matrix<double, 3, 2>() << p.e1, p.e2).finished();
    p.cross = quadric_section(p, p.c, U).e;
  }
}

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

}  // namespace

struct Solid::Impl {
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

  std::vector<Prim2> section_primitives(const Plane& plane) const {
    Eigen::Matrix<double, 3, 2> U;
    U.col(0) = plane.u;
    U.col(1) = plane.v;
    std::vector<Prim2> out;
    out.reserve(prims.size());
    for (const auto& q : prims) {
      if (q.kind == Kind::HalfSpace) {
        Prim2 h;
        const Vector2d m = U.transpose() * q.n;
        const double k = q.n.dot(plane.origin - q.c);
        if (m.norm() < 1e-12) {
          h.type = k <= 0 ? Prim2::Full : Prim2::Empty;
        } else {
          h.type = Prim2::Line;
          h.n = m.normalized();
          h.p = -k / m.squaredNorm() * m;
        }
        out.push_back(h);
      } else {
        out.push_back(quadric_section(q, plane.origin, U));
      }
    }
    return out;
  }

  // Boundary arcs of the 2D region, chained into loops.
  void boundary(const std::vector<Prim2>& p2, std::vector<std::vector<Arc>>& loops_out) const {
    auto region = [&](const Vector2d& w) {
      return eval(*root, [&](int i) { return p2[static_cast<std::size_t>(i)].inside(w); });
    };
    const std::size_t n = p2.size();
    std::vector<std::vector<double>> params(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (p2[i].type == Prim2::Empty || p2[i].type == Prim2::Full) continue;
      for (std::size_t j = i + 1; j < n; ++j) {
        if (p2[j].type == Prim2::Empty || p2[j].type == Prim2::Full) continue;
        const Prim2& A = p2[i];
        const Prim2& B = p2[j];
        if (A.type == Prim2::Line && B.type == Prim2::Line) {
          const Vector2d d1 = A.dir(), d2 = B.dir();
          const double cr = d1.x() * d2.y() - d1.y() * d2.x();
          if (std::abs(cr) < 1e-14) continue;
          const Vector2d r = B.p - A.p;
          const double s = (r.x() * d2.y() - r.y() * d2.x()) / cr;
          const double t = (r.x() * d1.y() - r.y() * d1.x()) / cr;
          params[i].push_back(s);
          params[j].push_back(t);
        } else if (A.type == Prim2::Line || B.type == Prim2::Line) {
          const std::size_t li = A.type == Prim2::Line ? i : j, ei = A.type == Prim2::Line ? j : i;
          const Prim2& L = p2[li];
          const Ellipse2& E = p2[ei].e;
          const Vector2d x0 = E.local(L.p);
          const Vector2d dd = Vector2d(L.dir().dot(E.a1) / E.ra, L.dir().dot(E.a2) / E.rb);
          const double qa = dd.squaredNorm(), qb = 2 * x0.dot(dd), qc = x0.squaredNorm() - 1;
          const double disc = qb * qb - 4 * qa * qc;
          if (disc <= 0) continue;
          const double sq = std::sqrt(disc);
          for (double s : {(-qb - sq) / (2 * qa), (-qb + sq) / (2 * qa)}) {
            params[li].push_back(s);
            const Vector2d l = x0 + s * dd;
            params[ei].push_back(std::atan2(l.y(), l.x()));
          }
        } else {
          // Ellipse-ellipse: sign changes of E2's implicit along E1, refined by bisection.
          const Ellipse2& E1 = A.e;
          const Ellipse2& E2 = B.e;
          constexpr int kSamples = 720;
          double t_prev = -kPi, f_prev = E2.value(E1.at(t_prev));
          for (int k = 1; k <= kSamples; ++k) {
            const double t = -kPi + 2 * kPi * k / kSamples;
            const double f = E2.value(E1.at(t));
            if ((f_prev < 0) != (f < 0)) {
              double lo = t_prev, hi = t, flo = f_prev;
              for (int it = 0; it < 60; ++it) {
                const double mid = 0.5 * (lo + hi);
                const double fm = E2.value(E1.at(mid));
                if ((fm < 0) == (flo < 0)) {
                  lo = mid;
                  flo = fm;
                } else {
                  hi = mid;
                }
              }
              const double tr = 0.5 * (lo + hi);
              params[i].push_back(tr);
              const Vector2d l = E2.local(E1.at(tr));
              params[j].push_back(std::atan2(l.y(), l.x()));
            }
            t_prev = t;
            f_prev = f;
          }
        }
      }
    }

    std::vector<Arc> arcs;
    auto point_of = [&](int i, double t) -> Vector2d {
      const Prim2& P = p2[static_cast<std::size_t>(i)];
      return P.type == Prim2::Ellipse ? P.e.at(t) : Vector2d(P.p + t * P.dir());
    };
    auto classify = [&](int i, double t0, double t1) {
      const Prim2& P = p2[static_cast<std::size_t>(i)];
      const double tm = 0.5 * (t0 + t1);
      const Vector2d m = point_of(i, tm);
      const Vector2d nrm = P.type == Prim2::Ellipse ? P.e.outward(m) : P.n;
      const bool in_minus = region(m - kEps * nrm), in_plus = region(m + kEps * nrm);
      if (in_minus != in_plus) arcs.push_back({i, t0, t1, in_minus});
    };
    for (std::size_t i = 0; i < n; ++i) {
      auto& ps = params[i];
      std::sort(ps.begin(), ps.end());
      if (p2[i].type == Prim2::Ellipse) {
        if (ps.empty()) {
          classify(static_cast<int>(i), -kPi, kPi);
        } else {
          for (std::size_t k = 0; k < ps.size(); ++k) {
            const double t0 = ps[k];
            const double t1 = k + 1 < ps.size() ? ps[k + 1] : ps[0] + 2 * kPi;
            if (t1 - t0 > 1e-12) classify(static_cast<int>(i), t0, t1);
          }
        }
      } else if (p2[i].type == Prim2::Line) {
        for (std::size_t k = 0; k + 1 < ps.size(); ++k)
          if (ps[k + 1] - ps[k] > 1e-12) classify(static_cast<int>(i), ps[k], ps[k + 1]);
      }
    }

    // Chain arcs end to start.
    auto start_of = [&](const Arc& a) { return point_of(a.prim, a.forward ? a.t0 : a.t1); };
    auto end_of = [&](const Arc& a) { return point_of(a.prim, a.forward ? a.t1 : a.t0); };
    std::vector<bool> used(arcs.size(), false);
    for (std::size_t s = 0; s < arcs.size(); ++s) {
      if (used[s]) continue;
      std::vector<Arc> loop{arcs[s]};
      used[s] = true;
      const Vector2d first = start_of(arcs[s]);
      Vector2d cur = end_of(arcs[s]);
      while ((cur - first).norm() > 1e-6) {
        double best = 1e-4;
        std::size_t best_k = arcs.size();
        for (std::size_t k = 0; k < arcs.size(); ++k) {
          if (used[k]) continue;
          const double d = (start_of(arcs[k]) - cur).norm();
          if (d < best) {
            best = d;
            best_k = k;
          }
        }
        if (best_k == arcs.size()) break;  // open chain (tangency): closed by a segment
        used[best_k] = true;
        loop.push_back(arcs[best_k]);
        cur = end_of(arcs[best_k]);
      }
      loops_out.push_back(std::move(loop));
    }
  }

  double arc_area(const std::vector<Prim2>& p2, const Arc& a) const {
    const Prim2& P = p2[static_cast<std::size_t>(a.prim)];
    double area;
    if (P.type == Prim2::Ellipse) {
      const Vector2d d = P.e.at(a.t1) - P.e.at(a.t0);
      area = 0.5 * (P.e.c.x() * d.y() - P.e.c.y() * d.x() + P.e.ra * P.e.rb * (a.t1 - a.t0));
    } else {
      const Vector2d s = P.p + a.t0 * P.dir(), e = P.p + a.t1 * P.dir();
      area = 0.5 * (s.x() * e.y() - s.y() * e.x());
    }
    return a.forward ? area : -area;
  }

  double section_area(const Plane& plane) const {
    const auto p2 = section_primitives(plane);
    std::vector<std::vector<Arc>> loops;
    boundary(p2, loops);
    double area = 0;
    for (const auto& loop : loops) {
      for (const auto& a : loop) area += arc_area(p2, a);
      // An open chain (a tangency missed by sampling) is closed by a segment.
      const auto point_of = [&](const Arc& a, bool end) {
        const Prim2& P = p2[static_cast<std::size_t>(a.prim)];
        const double t = (a.forward == end) ? a.t1 : a.t0;
        return P.type == Prim2::Ellipse ? P.e.at(t) : Vector2d(P.p + t * P.dir());
      };
      const Vector2d e = point_of(loop.back(), true), s = point_of(loop.front(), false);
      area += 0.5 * (e.x() * s.y() - e.y() * s.x());
    }
    return area;
  }

  // Which primitives' arcs bound the section, in order: changes exactly where
  // the section's topology changes (kinks of the area function).
  std::vector<int> signature(const Plane& plane) const {
    const auto p2 = section_primitives(plane);
    std::vector<std::vector<Arc>> loops;
    boundary(p2, loops);
    std::vector<int> sig;
    for (const auto& loop : loops) {
      for (const auto& a : loop) sig.push_back(a.prim * 2 + (a.forward ? 1 : 0));
      sig.push_back(-1);
    }
    std::sort(sig.begin(), sig.end());
    return sig;
  }

  std::vector<Vector3d> crease_points() const;
};

Solid::Solid(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

namespace {
std::shared_ptr<Solid::Impl> single(Primitive p) {
  finish_primitive(p);
  auto impl = std::make_shared<Solid::Impl>();
  impl->prims.push_back(p);
  auto leaf = std::make_shared<Node>();
  leaf->prim = 0;
  impl->root = leaf;
  impl->crease_base = std::make_shared<Solid::Impl::CreaseBase>(impl->prims);
  return impl;
}
}  // namespace

Solid Solid::ellipsoid(const Vector3d& centre, const Matrix3d& rotation,
                       const Vector3d& semi_axes_mm) {
  if (!(semi_axes_mm.minCoeff() > 0) || !semi_axes_mm.allFinite())
    throw InvalidInputError("ellipsoid semi-axes must be finite and > 0");
  Primitive p;
  p.kind = Kind::Ellipsoid;
  p.c = centre;
  p.M = rotation * semi_axes_mm.asDiagonal();
  return Solid(single(p));
}

Solid Solid::cylinder(const Vector3d& centre, const Matrix3d& rotation, double radius_u_mm,
                      double radius_v_mm) {
  if (!(radius_u_mm > 0) || !(radius_v_mm > 0))
    throw InvalidInputError("cylinder radii must be > 0");
  Primitive p;
  p.kind = Kind::Cylinder;
  p.c = centre;
  p.M = rotation * Vector3d(radius_u_mm, radius_v_mm, 1.0).asDiagonal();
  return Solid(single(p));
}

Solid Solid::half_space(const Vector3d& point, const Vector3d& normal) {
  if (!(normal.norm() > 0)) throw InvalidInputError("half-space normal must be non-zero");
  Primitive p;
  p.kind = Kind::HalfSpace;
  p.c = point;
  p.n = normal.normalized();
  return Solid(single(p));
}

namespace {
std::shared_ptr<Solid::Impl> combine(const Solid::Impl& a, const Solid::Impl& b, Node::Op op) {
  auto result = std::make_shared<Solid::Impl>();
  Solid::Impl& out = *result;
  out.prims = a.prims;
  out.prims.insert(out.prims.end(), b.prims.begin(), b.prims.end());
  auto node = std::make_shared<Node>();
  node->op = op;
  node->a = a.root;
  node->b = offset_tree(b.root, static_cast<int>(a.prims.size()));
  out.root = node;
  out.crease_base = std::make_shared<Solid::Impl::CreaseBase>(out.prims);
  return result;
}
}  // namespace

Solid Solid::operator&(const Solid& o) const { return Solid(combine(*impl_, *o.impl_, Node::And)); }
Solid Solid::operator|(const Solid& o) const { return Solid(combine(*impl_, *o.impl_, Node::Or)); }
Solid Solid::operator-(const Solid& o) const {
  return Solid(combine(*impl_, *o.impl_, Node::Minus));
}

Solid Solid::transformed(const Eigen::Affine3d& map) const {
  const Matrix3d L = map.linear();
  if (std::abs(L.determinant()) < 1e-12)
    throw InvalidInputError("Solid::transformed: the map is not invertible");
  auto out = std::make_shared<Impl>();
  out->root = impl_->root;
  out->crease_base = impl_->crease_base;
  out->from_base = map * impl_->from_base;
  const Matrix3d Linv_t = L.inverse().transpose();
  for (Primitive p : impl_->prims) {
    if (p.kind == Kind::HalfSpace) {
      p.c = map * p.c;
      p.n = (Linv_t * p.n).normalized();
    } else {
      p.c = map * p.c;
      p.M = L * p.M;
    }
    finish_primitive(p);
    out->prims.push_back(p);
  }
  return Solid(out);
}

bool Solid::inside(const Vector3d& p) const { return impl_->inside(p); }
double Solid::implicit(const Vector3d& p) const { return impl_->implicit(p); }

std::vector<SectionLoop> Solid::section(const Plane& plane, double max_spacing_mm) const {
  if (!(max_spacing_mm > 0)) throw InvalidInputError("section: point spacing must be > 0");
  const auto p2 = impl_->section_primitives(plane);
  std::vector<std::vector<Arc>> loops;
  impl_->boundary(p2, loops);
  std::vector<SectionLoop> out;
  for (const auto& loop : loops) {
    SectionLoop sl;
    for (const auto& a : loop) {
      sl.exact_signed_area_mm2 += impl_->arc_area(p2, a);
      const Prim2& P = p2[static_cast<std::size_t>(a.prim)];
      int count;
      if (P.type == Prim2::Ellipse)
        count = std::max(1, static_cast<int>(std::ceil(std::max(P.e.ra, P.e.rb) * (a.t1 - a.t0) /
                                                       max_spacing_mm)));
      else
        count = std::max(1, static_cast<int>(std::ceil((a.t1 - a.t0) / max_spacing_mm)));
      for (int k = 0; k < count; ++k) {
        const double f = static_cast<double>(k) / count;
        const double t = a.forward ? a.t0 + f * (a.t1 - a.t0) : a.t1 - f * (a.t1 - a.t0);
        const Vector2d w = P.type == Prim2::Ellipse ? P.e.at(t) : Vector2d(P.p + t * P.dir());
        sl.points.push_back(plane.origin + w.x() * plane.u + w.y() * plane.v);
      }
    }
    if (sl.points.size() >= 3) out.push_back(std::move(sl));
  }
  return out;
}

double Solid::section_area_mm2(const Plane& plane) const { return impl_->section_area(plane); }

namespace {
std::vector<double> breakpoints(const std::vector<Primitive>& prims, const Vector3d& axis,
                                const std::function<std::vector<Prim2>(const Plane&)>& sect) {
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
  (void)sect;
  std::sort(bp.begin(), bp.end());
  bp.erase(
      std::unique(bp.begin(), bp.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
      bp.end());
  return bp;
}
}  // namespace

double Solid::volume_ml(const Vector3d& axis_in) const {
  const Vector3d axis = axis_in.normalized();
  auto bp = breakpoints(impl_->prims, axis, {});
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
  const auto bp = breakpoints(impl_->prims, axis, {});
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

std::vector<Vector3d> Solid::Impl::crease_points() const {
  std::call_once(crease_base->once, [&] {
    // Sample on the untransformed ancestor (its primitives, as they were).
    Impl base;
    base.root = root;
    base.prims = crease_base->prims;
    const double h = crease_base->spacing;
    for (int d = 0; d < 3; ++d) {
      const Vector3d axis = Vector3d::Unit(d);
      const auto bp = breakpoints(base.prims, axis, {});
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

json Solid::to_json() const {
  json prims = json::array();
  for (const auto& q : impl_->prims) {
    json j;
    j["kind"] = q.kind == Kind::Ellipsoid  ? "ellipsoid"
                : q.kind == Kind::Cylinder ? "cylinder"
                                           : "half_space";
    j["c"] = {q.c.x(), q.c.y(), q.c.z()};
    if (q.kind == Kind::HalfSpace) {
      j["n"] = {q.n.x(), q.n.y(), q.n.z()};
    } else {
      j["M"] = json::array();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) j["M"].push_back(q.M(r, c));
    }
    prims.push_back(j);
  }
  std::function<json(const Node&)> tree = [&](const Node& n) -> json {
    if (n.op == Node::Leaf) return n.prim;
    const char* op = n.op == Node::And ? "and" : n.op == Node::Or ? "or" : "minus";
    return json{{"op", op}, {"a", tree(*n.a)}, {"b", tree(*n.b)}};
  };
  return json{{"primitives", prims}, {"tree", tree(*impl_->root)}};
}

Solid Solid::from_json(const json& j) {
  try {
    auto impl = std::make_shared<Impl>();
    for (const auto& jp : j.at("primitives")) {
      Primitive p;
      const std::string kind = jp.at("kind").get<std::string>();
      p.c = Vector3d(jp.at("c")[0].get<double>(), jp.at("c")[1].get<double>(),
                     jp.at("c")[2].get<double>());
      if (kind == "half_space") {
        p.kind = Kind::HalfSpace;
        p.n = Vector3d(jp.at("n")[0].get<double>(), jp.at("n")[1].get<double>(),
                       jp.at("n")[2].get<double>());
      } else if (kind == "ellipsoid" || kind == "cylinder") {
        p.kind = kind == "ellipsoid" ? Kind::Ellipsoid : Kind::Cylinder;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            p.M(r, c) = jp.at("M").at(static_cast<std::size_t>(3 * r + c)).get<double>();
        if (std::abs(p.M.determinant()) < 1e-12)
          throw InvalidInputError("solid: singular primitive matrix");
      } else {
        throw InvalidInputError("solid: unknown primitive kind '" + kind + "'");
      }
      finish_primitive(p);
      impl->prims.push_back(p);
    }
    const int count = static_cast<int>(impl->prims.size());
    std::function<std::shared_ptr<const Node>(const json&)> tree =
        [&](const json& t) -> std::shared_ptr<const Node> {
      auto n = std::make_shared<Node>();
      if (t.is_number_integer()) {
        n->prim = t.get<int>();
        if (n->prim < 0 || n->prim >= count)
          throw InvalidInputError("solid: primitive index out of range");
        return n;
      }
      const std::string op = t.at("op").get<std::string>();
      n->op = op == "and"     ? Node::And
              : op == "or"    ? Node::Or
              : op == "minus" ? Node::Minus
                              : Node::Leaf;
      if (n->op == Node::Leaf) throw InvalidInputError("solid: unknown operation '" + op + "'");
      n->a = tree(t.at("a"));
      n->b = tree(t.at("b"));
      return n;
    };
    impl->root = tree(j.at("tree"));
    impl->crease_base = std::make_shared<Impl::CreaseBase>(impl->prims);
    return Solid(impl);
  } catch (const json::exception& e) {
    throw InvalidInputError(std::string("solid: malformed description (") + e.what() + ")");
  }
}

}  // namespace rvbench::phantoms
