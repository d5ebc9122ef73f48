// Interpolation across a detected planar cut (points/cut_planes.h): the
// wall interpolated between two layers, clipped at each level by the
// plane's line there.
#include <algorithm>
#include <cmath>
#include <optional>

#include "points/cut_planes.h"
#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
bool finite_positive(double x) { return std::isfinite(x) && x > 0; }
}  // namespace

HalfPlane2 half_plane_on_layer(const CutPlane& plane, const ContourStack& stack,
                               double position_mm) {
  const Vector2d m(plane.normal.dot(stack.u), plane.normal.dot(stack.v));
  const double c =
      plane.offset - plane.normal.dot(stack.origin) - plane.normal.dot(stack.normal) * position_mm;
  const double len = m.norm();
  return {m / len, c / len};
}

namespace {

HalfPlane2 reversed(const HalfPlane2& h) { return HalfPlane2{-h.m, -h.c}; }

// The parts of a polygon on the inside of a half-plane; nullopt where the
// polygon is not simple (its crossings with the line do not pair up).
std::optional<std::vector<Polygon2>> parts_inside(const Polygon2& p, const HalfPlane2& h) {
  std::vector<Polygon2> out;
  if (p.empty()) return out;
  const auto pieces = clip_to_half_plane(p, h);
  const bool some_inside = reach_beyond(p, reversed(h)) > 0;
  if (pieces.empty() && some_inside) return std::nullopt;
  for (const auto& q : pieces)
    if (q.size() >= 3 && signed_area(q) > 0) out.push_back(q);
  return out;
}

// plane_cut_interpolate across a partial plane (see its contract): every
// field on one grid over both sides.
class PartialPlaneInterpolation {
 public:
  PartialPlaneInterpolation(const CutSide& sa, const CutSide& sb, double gap_mm, double g)
      : sa_(sa), sb_(sb), gap_mm_(gap_mm), g_(g) {
    lo_ = sa.contour[0];
    hi_ = sa.contour[0];
    for (const auto* p : {&sa.contour, &sb.contour})
      for (const auto& q : *p) {
        lo_ = lo_.cwiseMin(q);
        hi_ = hi_.cwiseMax(q);
      }
    lo_ -= Vector2d::Constant(std::max(4 * g, 0.25 * gap_mm));
    hi_ += Vector2d::Constant(std::max(4 * g, 0.25 * gap_mm));
    shape_ = grid_covering(lo_, hi_, g, 0.0);
    n_ = shape_.values.size();
  }

  std::vector<std::vector<Polygon2>> run(const std::vector<double>& ts, double spacing_mm) {
    const auto A = side_of(sa_), B = side_of(sb_);
    if (!A || !B) return {};
    // The walls on each side: own part, and the other's part where it lies
    // beyond own line (from two cells inside it) but on the other's side.
    const double g = g_;
    std::vector<double> wa(n_), wb(n_), ba(n_), bb(n_);
    for (std::size_t c = 0; c < n_; ++c) {
      wa[c] = std::min(A->sd[c], std::max({B->ext_in[c], -A->line[c] - 2 * g, B->line[c]}));
      wb[c] = std::min(B->sd[c], std::max({A->ext_in[c], -B->line[c] - 2 * g, A->line[c]}));
      ba[c] = std::min(A->sd_out[c], std::max({B->ext_out[c], A->line[c] - 2 * g, -B->line[c]}));
      bb[c] = std::min(B->sd_out[c], std::max({A->ext_out[c], B->line[c] - 2 * g, -A->line[c]}));
    }
    std::vector<std::vector<Polygon2>> out;
    ScalarGrid2 blend = shape_;
    for (double t : ts) {
      Vector2d m = (1 - t) * sa_.half_plane.m + t * sb_.half_plane.m;
      const double len = m.norm();
      if (!(len > 0)) return {};
      const HalfPlane2 h{m / len, ((1 - t) * sa_.half_plane.c + t * sb_.half_plane.c) / len};
      const std::vector<double> l = line_field(h);
      for (std::size_t c = 0; c < n_; ++c) {
        const double w = (1 - t) * wa[c] + t * wb[c], b = (1 - t) * ba[c] + t * bb[c];
        blend.values[c] = std::min(std::max(w, l[c]), std::max(b, -l[c] - g));
      }
      auto sections = sections_of(blend, spacing_mm);
      if (!sections || sections->empty()) return {};
      out.push_back(std::move(*sections));
    }
    return out;
  }

 private:
  struct Side {
    std::vector<double> sd, sd_in,
        sd_out;                           // the whole contour, its parts inside and beyond the line
    std::vector<double> ext_in, ext_out;  // the same extrapolated to the other side's layer
    std::vector<double> line;             // <= 0 inside
  };

  // Signed distance to polygons on the grid, capped far outside so that blends stay finite.
  std::vector<double> field(const std::vector<Polygon2>& polys) const {
    constexpr double kFar = 1e6;
    ScalarGrid2 f = signed_distance_grid(polys, lo_, hi_, g_);  // laid out as shape_
    for (auto& v : f.values) v = std::min(v, kFar);
    return f.values;
  }

  std::vector<double> line_field(const HalfPlane2& h) const {
    std::vector<double> l(n_);
    for (int j = 0; j < shape_.ny; ++j)
      for (int i = 0; i < shape_.nx; ++i)
        l[static_cast<std::size_t>(j) * static_cast<std::size_t>(shape_.nx) +
          static_cast<std::size_t>(i)] = h.m.dot(shape_.origin + g_ * Vector2d(i, j)) - h.c;
    return l;
  }

  std::optional<Side> side_of(const CutSide& s) const {
    const auto in = parts_inside(s.contour, s.half_plane),
               out = parts_inside(s.contour, reversed(s.half_plane));
    if (!in || !out) return std::nullopt;
    Side r;
    r.line = line_field(s.half_plane);
    r.sd = field({s.contour});
    r.sd_in = field(*in);
    r.sd_out = field(*out);
    r.ext_in = r.sd_in;
    r.ext_out = r.sd_out;
    if (s.beyond.empty()) return r;
    // Extrapolation through the partner beyond, part by part, where the
    // part's signed distance is its wall's (not the line's) and the partner
    // has that part.
    const auto bin = parts_inside(s.beyond, s.beyond_half_plane),
               bout = parts_inside(s.beyond, reversed(s.beyond_half_plane));
    if (!bin || !bout) return std::nullopt;
    const double w = gap_mm_ / s.beyond_mm;
    auto extrapolate = [&](std::vector<double>& e, const std::vector<double>& own,
                           const std::vector<Polygon2>& partner, bool own_empty) {
      if (partner.empty() || own_empty) return;
      const std::vector<double> sf = field(partner);
      for (std::size_t c = 0; c < n_; ++c)
        if (std::abs(r.line[c]) > std::abs(own[c]) + g_) e[c] = own[c] + w * (own[c] - sf[c]);
    };
    extrapolate(r.ext_in, r.sd_in, *bin, in->empty());
    extrapolate(r.ext_out, r.sd_out, *bout, out->empty());
    return r;
  }

  // The blend's loops resampled at spacing_mm; nullopt when one is a hole
  // or cannot be resampled into a simple CCW polygon.
  std::optional<std::vector<Polygon2>> sections_of(const ScalarGrid2& blend,
                                                   double spacing_mm) const {
    std::vector<Polygon2> sections;
    for (auto& loop : iso_contours(blend, 0.0, true, g_ * g_)) {
      const double area = signed_area(loop);
      if (area < -spacing_mm * spacing_mm) return std::nullopt;  // the sections hold no hole
      if (area <= spacing_mm * spacing_mm) continue;
      Polygon2 r = resample_spacing(loop, spacing_mm);
      if (r.size() < 3 || signed_area(r) <= 0 || find_self_intersection(r).first >= 0)
        return std::nullopt;
      sections.push_back(std::move(r));
    }
    return sections;
  }

  const CutSide& sa_;
  const CutSide& sb_;
  const double gap_mm_, g_;
  Vector2d lo_, hi_;
  ScalarGrid2 shape_;
  std::size_t n_ = 0;
};

std::vector<std::vector<Polygon2>> partial_plane_interpolate(const CutSide& sa, const CutSide& sb,
                                                             const std::vector<double>& ts,
                                                             double gap_mm, double spacing_mm,
                                                             double g) {
  return PartialPlaneInterpolation(sa, sb, gap_mm, g).run(ts, spacing_mm);
}

// A side's wall W = own u (V \ own half-plane): the own polygon itself
// where the other lies inside its half-plane (the less cut side), else the
// own region united with the other side's region extrapolated to this layer
// (V) in the strip between the two lines. Signed distances on the grid of
// `grid_mm` over [lo, hi]. Empty where W is not one region.
Polygon2 wall_of(const CutSide& own, const CutSide& other, const Vector2d& lo, const Vector2d& hi,
                 double grid_mm, double gap_mm) {
  const HalfPlane2& h = own.half_plane;
  if (reach_beyond(other.contour, h) <= grid_mm) return own.contour;
  const ScalarGrid2 so = signed_distance_grid({own.contour}, lo, hi, grid_mm);
  // The borrowed region lies in the strip between the two lines (from 2
  // grid cells inside this side's, so that the union has no seam there):
  // the other side's fields are sampled on the window of the grid that
  // covers the strip, and the region is empty elsewhere.
  auto beyond_line = [&](const Vector2d& x) { return -(h.m.dot(x) - h.c) - 2 * grid_mm; };
  auto within_other = [&](const Vector2d& x) {
    return other.half_plane.m.dot(x) - other.half_plane.c;
  };
  Polygon2 box{so.origin, so.origin + Vector2d((so.nx - 1) * grid_mm, 0),
               so.origin + Vector2d((so.nx - 1) * grid_mm, (so.ny - 1) * grid_mm),
               so.origin + Vector2d(0, (so.ny - 1) * grid_mm)};
  std::vector<Polygon2> strip;
  for (const auto& piece : clip_to_half_plane(box, {-h.m, -h.c + 3 * grid_mm}))
    for (auto& part : clip_to_half_plane(piece, {other.half_plane.m, other.half_plane.c + grid_mm}))
      strip.push_back(std::move(part));
  if (strip.empty()) return {};
  Vector2d slo = strip[0][0], shi = strip[0][0];
  for (const auto& piece : strip)
    for (const auto& q : piece) {
      slo = slo.cwiseMin(q);
      shi = shi.cwiseMax(q);
    }
  const int i0 = std::max(0, static_cast<int>(std::floor((slo.x() - so.origin.x()) / grid_mm)) - 1);
  const int j0 = std::max(0, static_cast<int>(std::floor((slo.y() - so.origin.y()) / grid_mm)) - 1);
  const int i1 =
      std::min(so.nx - 1, static_cast<int>(std::ceil((shi.x() - so.origin.x()) / grid_mm)) + 1);
  const int j1 =
      std::min(so.ny - 1, static_cast<int>(std::ceil((shi.y() - so.origin.y()) / grid_mm)) + 1);
  const Vector2d wlo = so.origin + grid_mm * Vector2d(i0, j0);
  const Vector2d whi =
      so.origin + grid_mm * Vector2d(i1 - 0.5, j1 - 0.5);  // ceil gives i1 - i0 + 1 columns
  const ScalarGrid2 sx = signed_distance_grid({other.contour}, wlo, whi, grid_mm);
  // The other side's region extrapolated to this layer, where its signed
  // distance is its wall's: within its own chord's reach (the distance to
  // its line no more than to its boundary) it is the chord's, and taken as is.
  std::vector<double> v = sx.values;
  if (!other.beyond.empty()) {
    const ScalarGrid2 sf = signed_distance_grid({other.beyond}, wlo, whi, grid_mm);
    const double w = gap_mm / other.beyond_mm;
    const HalfPlane2& ho = other.half_plane;
    // Only a side that reaches its line has a chord there.
    const bool chorded = reach_beyond(other.contour, ho) > -grid_mm;
    for (int j = 0; j < sx.ny; ++j)
      for (int i = 0; i < sx.nx; ++i) {
        const std::size_t c = static_cast<std::size_t>(j) * static_cast<std::size_t>(sx.nx) +
                              static_cast<std::size_t>(i);
        const Vector2d x = sx.origin + Vector2d(i * sx.spacing.x(), j * sx.spacing.y());
        if (!chorded || std::abs(ho.m.dot(x) - ho.c) > std::abs(sx.values[c]) + grid_mm)
          v[c] = sx.values[c] + w * (sx.values[c] - sf.values[c]);
      }
  }
  ScalarGrid2 g = so;
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
                            static_cast<std::size_t>(i);
      const std::size_t cw = static_cast<std::size_t>(j - j0) * static_cast<std::size_t>(sx.nx) +
                             static_cast<std::size_t>(i - i0);
      const Vector2d x = g.origin + Vector2d(i * g.spacing.x(), j * g.spacing.y());
      g.values[c] = std::min(so.values[c], std::max({v[cw], beyond_line(x), within_other(x)}));
    }
  Polygon2 main;
  double main_area = 0, rest = 0;
  for (auto& loop : iso_contours(g, 0.0, true, grid_mm * grid_mm)) {
    const double area = signed_area(loop);
    if (area <= 0) return {};  // a hole: not one region
    if (area > main_area) {
      rest += main_area;
      main_area = area;
      main = std::move(loop);
    } else {
      rest += area;
    }
  }
  if (main.empty() || rest > 0.01 * main_area) return {};
  return main;
}

}  // namespace

std::vector<std::vector<Polygon2>> plane_cut_interpolate(
    const CutSide& sa, const CutSide& sb, const std::vector<double>& ts, double gap_mm,
    double spacing_mm, const CutPlaneParams& params, const CorrespondenceParams& correspondence) {
  const double grid_mm = params.grid_mm;
  for (double t : ts)
    if (!(t > 0 && t < 1))
      throw InvalidInputError("plane_cut_interpolate: fractions must lie in (0, 1)");
  for (const CutSide* side : {&sa, &sb}) {
    if (side->contour.size() < 3 || (!side->beyond.empty() && side->beyond.size() < 3))
      throw InvalidInputError("plane_cut_interpolate: a polygon has fewer than 3 points");
    if (!side->beyond.empty() && !finite_positive(side->beyond_mm))
      throw InvalidInputError("plane_cut_interpolate: beyond_mm must be finite and > 0");
  }
  if (!finite_positive(gap_mm) || !finite_positive(spacing_mm) || !finite_positive(grid_mm))
    throw InvalidInputError("plane_cut_interpolate: gap, spacing and grid must be finite and > 0");
  const Polygon2 &a = sa.contour, &b = sb.contour;
  const HalfPlane2 &ha = sa.half_plane, &hb = sb.half_plane;
  auto outside = [](const Polygon2& p, const HalfPlane2& h, double tol) {
    return reach_beyond(p, h) > tol;
  };
  Vector2d lo = a[0], hi = a[0];
  for (const auto* p : {&a, &b})
    for (const auto& q : *p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  // The walls: the two sides' extent and a margin for extrapolated ones.
  lo -= Vector2d::Constant(std::max(4 * grid_mm, 0.25 * gap_mm));
  hi += Vector2d::Constant(std::max(4 * grid_mm, 0.25 * gap_mm));
  // The plane bounds the shape only if each side lies within its own
  // half-plane; otherwise it bounds one structure of a union.
  if (outside(a, ha, grid_mm) || outside(b, hb, grid_mm)) {
    if (!params.partial_planes) return {};
    return partial_plane_interpolate(sa, sb, ts, gap_mm, spacing_mm, grid_mm);
  }
  const Polygon2 wa = wall_of(sa, sb, lo, hi, grid_mm, gap_mm),
                 wb = wall_of(sb, sa, lo, hi, grid_mm, gap_mm);
  if (wa.size() < 3 || wb.size() < 3) return {};
  const Polygon2 ra = resample_spacing(wa, spacing_mm), rb = resample_spacing(wb, spacing_mm);
  const ContourCorrespondence corr = correspond_contours(ra, rb, gap_mm, correspondence);
  const ArcLengthCurve ca(ra), cb(rb);
  const std::size_t n = corr.fa.size() - 1;
  // Cubic Hermite through the corresponding points, with tangents from the
  // partners beyond that the plane does not cut (a cut partner's points
  // follow its cut, not the wall); the chord where there is none.
  std::vector<Vector2d> P0(n), P1(n), M0(n), M1(n);
  for (std::size_t q = 0; q < n; ++q) {
    P0[q] = ca.at(corr.fa[q]);
    P1[q] = cb.at(corr.fb[q]);
    M0[q] = M1[q] = (P1[q] - P0[q]) / gap_mm;
  }
  if (!sa.beyond.empty() && !sa.beyond_is_cut) {
    const Polygon2 rp = resample_spacing(sa.beyond, spacing_mm);
    const ContourCorrespondence c = correspond_contours(rp, ra, sa.beyond_mm, correspondence);
    const ArcLengthCurve cp(rp);
    for (std::size_t q = 0; q < n; ++q)
      M0[q] = (P1[q] - cp.at(c.a_of_b(corr.fa[q]))) / (gap_mm + sa.beyond_mm);
  }
  if (!sb.beyond.empty() && !sb.beyond_is_cut) {
    const Polygon2 rn = resample_spacing(sb.beyond, spacing_mm);
    const ContourCorrespondence c = correspond_contours(rb, rn, sb.beyond_mm, correspondence);
    const ArcLengthCurve cn(rn);
    for (std::size_t q = 0; q < n; ++q)
      M1[q] = (cn.at(c.b_of_a(corr.fb[q])) - P0[q]) / (gap_mm + sb.beyond_mm);
  }
  std::vector<std::vector<Polygon2>> out;
  for (double t : ts) {
    const Polygon2 w = hermite_section(P0, P1, M0, M1, gap_mm, t, spacing_mm);
    if (w.empty()) return {};
    Vector2d m = (1 - t) * ha.m + t * hb.m;
    const double len = m.norm();
    if (!(len > 0)) return {};
    const HalfPlane2 h{m / len, ((1 - t) * ha.c + t * hb.c) / len};
    std::vector<Polygon2> sections;
    for (auto& piece : clip_to_half_plane(w, h)) {
      if (piece.size() < 3 || signed_area(piece) <= spacing_mm * spacing_mm) continue;
      Polygon2 r = resample_spacing(piece, spacing_mm);
      if (signed_area(r) <= 0 || find_self_intersection(r).first >= 0) return {};
      sections.push_back(std::move(r));
    }
    if (sections.empty()) return {};
    out.push_back(std::move(sections));
  }
  return out;
}

}  // namespace rvbench::recon
