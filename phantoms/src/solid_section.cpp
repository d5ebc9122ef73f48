// Exact sections of a solid by a plane: arcs of ellipses and lines, their
// loops and areas.
#include <algorithm>
#include <nlohmann/json.hpp>

#include "phantoms/solid.h"
#include "rvbench/errors.h"
#include "solid_impl.h"

namespace rvbench::phantoms {
using namespace solid_detail;
using nlohmann::json;

std::vector<Prim2> Solid::Impl::section_primitives(const Plane& plane) const {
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

namespace {

// Crossings of two section primitives, as parameters on each (a line's
// arc length from its point, an ellipse's angle), appended to ti and tj.
void line_line_crossing(const Prim2& A, const Prim2& B, std::vector<double>& ti,
                        std::vector<double>& tj) {
  const Vector2d d1 = A.dir(), d2 = B.dir();
  const double cr = d1.x() * d2.y() - d1.y() * d2.x();
  if (std::abs(cr) < 1e-14) return;
  const Vector2d r = B.p - A.p;
  ti.push_back((r.x() * d2.y() - r.y() * d2.x()) / cr);
  tj.push_back((r.x() * d1.y() - r.y() * d1.x()) / cr);
}

void line_ellipse_crossings(const Prim2& L, const Ellipse2& E, std::vector<double>& tl,
                            std::vector<double>& te) {
  const Vector2d x0 = E.local(L.p);
  const Vector2d dd = Vector2d(L.dir().dot(E.a1) / E.ra, L.dir().dot(E.a2) / E.rb);
  const double qa = dd.squaredNorm(), qb = 2 * x0.dot(dd), qc = x0.squaredNorm() - 1;
  const double disc = qb * qb - 4 * qa * qc;
  if (disc <= 0) return;
  const double sq = std::sqrt(disc);
  for (double s : {(-qb - sq) / (2 * qa), (-qb + sq) / (2 * qa)}) {
    tl.push_back(s);
    const Vector2d l = x0 + s * dd;
    te.push_back(std::atan2(l.y(), l.x()));
  }
}

// Sign changes of E2's implicit along E1, refined by bisection.
void ellipse_ellipse_crossings(const Ellipse2& E1, const Ellipse2& E2, std::vector<double>& t1s,
                               std::vector<double>& t2s) {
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
      t1s.push_back(tr);
      const Vector2d l = E2.local(E1.at(tr));
      t2s.push_back(std::atan2(l.y(), l.x()));
    }
    t_prev = t;
    f_prev = f;
  }
}

bool bounded(const Prim2& p) { return p.type != Prim2::Empty && p.type != Prim2::Full; }

// Per primitive, the parameters where another primitive's boundary crosses its own.
std::vector<std::vector<double>> crossing_params(const std::vector<Prim2>& p2) {
  const std::size_t n = p2.size();
  std::vector<std::vector<double>> params(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!bounded(p2[i])) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!bounded(p2[j])) continue;
      const Prim2& A = p2[i];
      const Prim2& B = p2[j];
      if (A.type == Prim2::Line && B.type == Prim2::Line) {
        line_line_crossing(A, B, params[i], params[j]);
      } else if (A.type == Prim2::Line || B.type == Prim2::Line) {
        const std::size_t li = A.type == Prim2::Line ? i : j, ei = A.type == Prim2::Line ? j : i;
        line_ellipse_crossings(p2[li], p2[ei].e, params[li], params[ei]);
      } else {
        ellipse_ellipse_crossings(A.e, B.e, params[i], params[j]);
      }
    }
  }
  return params;
}

Vector2d point_of(const std::vector<Prim2>& p2, int i, double t) {
  const Prim2& P = p2[static_cast<std::size_t>(i)];
  return P.type == Prim2::Ellipse ? P.e.at(t) : Vector2d(P.p + t * P.dir());
}

// The loops of `arcs`, each arc followed by the unused one that starts
// nearest (within 1e-4 mm) to its end.
void chain_arcs(const std::vector<Prim2>& p2, const std::vector<Arc>& arcs,
                std::vector<std::vector<Arc>>& loops_out) {
  auto start_of = [&](const Arc& a) { return point_of(p2, a.prim, a.forward ? a.t0 : a.t1); };
  auto end_of = [&](const Arc& a) { return point_of(p2, a.prim, a.forward ? a.t1 : a.t0); };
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

}  // namespace

void Solid::Impl::boundary(const std::vector<Prim2>& p2,
                           std::vector<std::vector<Arc>>& loops_out) const {
  auto region = [&](const Vector2d& w) {
    return eval(*root, [&](int i) { return p2[static_cast<std::size_t>(i)].inside(w); });
  };
  // The pieces of each primitive's boundary between crossings that separate
  // the region from its outside, oriented with the region on their left.
  std::vector<Arc> arcs;
  auto classify = [&](int i, double t0, double t1) {
    const Prim2& P = p2[static_cast<std::size_t>(i)];
    const Vector2d m = point_of(p2, i, 0.5 * (t0 + t1));
    const Vector2d nrm = P.type == Prim2::Ellipse ? P.e.outward(m) : P.n;
    const bool in_minus = region(m - kEps * nrm), in_plus = region(m + kEps * nrm);
    if (in_minus != in_plus) arcs.push_back({i, t0, t1, in_minus});
  };
  auto params = crossing_params(p2);
  for (std::size_t i = 0; i < p2.size(); ++i) {
    auto& ps = params[i];
    std::sort(ps.begin(), ps.end());
    const int pi = static_cast<int>(i);
    if (p2[i].type == Prim2::Ellipse) {
      if (ps.empty()) classify(pi, -kPi, kPi);
      for (std::size_t k = 0; k < ps.size(); ++k) {
        const double t0 = ps[k];
        const double t1 = k + 1 < ps.size() ? ps[k + 1] : ps[0] + 2 * kPi;
        if (t1 - t0 > 1e-12) classify(pi, t0, t1);
      }
    } else if (p2[i].type == Prim2::Line) {
      for (std::size_t k = 0; k + 1 < ps.size(); ++k)
        if (ps[k + 1] - ps[k] > 1e-12) classify(pi, ps[k], ps[k + 1]);
    }
  }
  chain_arcs(p2, arcs, loops_out);
}

double Solid::Impl::arc_area(const std::vector<Prim2>& p2, const Arc& a) const {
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

double Solid::Impl::section_area(const Plane& plane) const {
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
std::vector<int> Solid::Impl::signature(const Plane& plane) const {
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

}  // namespace rvbench::phantoms
