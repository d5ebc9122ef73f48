// CSG solids of quadrics and half-spaces: primitives, the tree, transforms.
#include "phantoms/solid.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "rvbench/errors.h"
#include "solid_impl.h"

namespace rvbench::phantoms {
using namespace solid_detail;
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

namespace solid_detail {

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

// GCC 12 reports JacobiSVD's singular values as maybe used uninitialized
// once this function is not inlined into its callers (a false positive: the
// constructor computes them); the warning is silenced here alone.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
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
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace solid_detail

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

}  // namespace rvbench::phantoms
