#include "points/long_axis_extension.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rvbench/iso_contour.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Where a section's plane meets the level plane at position s, in the
// stack's (u, v) frame: w0 + tau * t.
struct LevelLine {
  Vector2d w0, t;
  bool valid = false;
};
LevelLine level_line(const ContourStack& stack, const LongAxisSection& sec, double s) {
  const Vector2d a(sec.normal.dot(stack.u), sec.normal.dot(stack.v));
  const double norm2 = a.squaredNorm();
  LevelLine l;
  if (norm2 < 1e-12) return l;  // the section is parallel to the level
  const double b = sec.normal.dot(sec.origin - stack.origin) - s * sec.normal.dot(stack.normal);
  l.w0 = a * (b / norm2);
  l.t = Vector2d(-a.y(), a.x()) / std::sqrt(norm2);
  l.valid = true;
  return l;
}

// An end of an interval along a line: its parameter, whether the interval
// starts there (entering), and for a contour, the arc position there.
struct End {
  double tau;
  bool entering;
  double arc = 0;
};

// The section's regions along the level line: interval ends, even-odd.
std::vector<End> section_ends(const ContourStack& stack, const LongAxisSection& sec,
                              const LevelLine& line, double s) {
  std::vector<double> taus;
  for (const auto& region : sec.regions) {
    const std::size_t n = region.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vector3d p = sec.origin + sec.u * region[i].x() + sec.v * region[i].y();
      const Vector3d q =
          sec.origin + sec.u * region[(i + 1) % n].x() + sec.v * region[(i + 1) % n].y();
      const double hp = stack.normal.dot(p - stack.origin) - s,
                   hq = stack.normal.dot(q - stack.origin) - s;
      if ((hp < 0) == (hq < 0)) continue;
      const Vector3d x = p + (hp / (hp - hq)) * (q - p);
      const Vector2d w((x - stack.origin).dot(stack.u), (x - stack.origin).dot(stack.v));
      taus.push_back(line.t.dot(w - line.w0));
    }
  }
  std::sort(taus.begin(), taus.end());
  std::vector<End> out;
  for (std::size_t i = 0; i < taus.size(); ++i) out.push_back({taus[i], i % 2 == 0});
  return out;
}

// The contour along the line: interval ends with their arc positions.
std::vector<End> contour_ends(const Polygon2& c, const std::vector<double>& arc,
                              const LevelLine& line) {
  const Vector2d nrm(-line.t.y(), line.t.x());
  std::vector<End> out;
  const std::size_t n = c.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double gp = nrm.dot(c[i] - line.w0), gq = nrm.dot(c[(i + 1) % n] - line.w0);
    if ((gp < 0) == (gq < 0)) continue;
    const double f = gp / (gp - gq);
    const Vector2d x = c[i] + f * (c[(i + 1) % n] - c[i]);
    out.push_back({line.t.dot(x - line.w0), false, arc[i] + f * (arc[i + 1] - arc[i])});
  }
  std::sort(out.begin(), out.end(), [](const End& a, const End& b) { return a.tau < b.tau; });
  for (std::size_t i = 0; i < out.size(); ++i) out[i].entering = i % 2 == 0;
  return out;
}

double signed_distance(const Polygon2& c, const Vector2d& w) {
  const double d = distance_to_boundary(w, c);
  return point_in_polygon(w, c) ? -d : d;
}

// Periodic linear interpolation of (arc, value) samples over [0, total).
double interpolate(const std::vector<std::pair<double, double>>& samples, double arc,
                   double total) {
  if (samples.size() == 1) return samples[0].second;
  auto it =
      std::upper_bound(samples.begin(), samples.end(), arc,
                       [](double a, const std::pair<double, double>& s) { return a < s.first; });
  const auto& hi = it == samples.end() ? samples.front() : *it;
  const auto& lo = it == samples.begin() ? samples.back() : *(it - 1);
  double span = hi.first - lo.first, off = arc - lo.first;
  if (span <= 0) span += total;
  if (off < 0) off += total;
  return lo.second + (hi.second - lo.second) * std::clamp(off / span, 0.0, 1.0);
}

// The distance to one end contour C and the arc position of the nearest
// point, on a grid covering C grown by `grow`: a level's field is
// d_C(w) - delta(arc of w's foot).
struct ContourField {
  ScalarGrid2 grid;  // values: d_C
  std::vector<double> foot;
  ContourField(const Polygon2& c, const std::vector<double>& arc, double grow, double grid_mm) {
    Vector2d lo = c.front(), hi = c.front();
    for (const auto& w : c) {
      lo = lo.cwiseMin(w);
      hi = hi.cwiseMax(w);
    }
    lo -= Vector2d::Constant(grow + 2 * grid_mm);
    hi += Vector2d::Constant(grow + 2 * grid_mm);
    grid = grid_covering(lo, hi, grid_mm, 1.0);
    foot.resize(grid.values.size());
    const std::size_t n = c.size();
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i) {
        const Vector2d w = grid.origin + Vector2d(i * grid.spacing.x(), j * grid.spacing.y());
        double best = std::numeric_limits<double>::infinity(), at = 0;
        for (std::size_t e = 0; e < n; ++e) {
          const Vector2d& a = c[e];
          const Vector2d ab = c[(e + 1) % n] - a;
          const double len2 = ab.squaredNorm();
          const double f = len2 > 0 ? std::clamp((w - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
          const double d2 = (w - a - f * ab).squaredNorm();
          if (d2 < best) {
            best = d2;
            at = arc[e] + f * (arc[e + 1] - arc[e]);
          }
        }
        const std::size_t idx = static_cast<std::size_t>(j) * static_cast<std::size_t>(grid.nx) +
                                static_cast<std::size_t>(i);
        grid.values[idx] = point_in_polygon(w, c) ? -std::sqrt(best) : std::sqrt(best);
        foot[idx] = at;
      }
  }
};

std::vector<double> arc_lengths(const Polygon2& c) {
  std::vector<double> arc(c.size() + 1, 0.0);
  for (std::size_t i = 0; i < c.size(); ++i)
    arc[i + 1] = arc[i] + (c[(i + 1) % c.size()] - c[i]).norm();
  return arc;
}

// How far the sections reach beyond the layer at s0 in direction dir (mm).
double section_reach(const ContourStack& stack, double s0, int dir) {
  double reach = 0;
  for (const auto& sec : stack.long_axis)
    for (const auto& region : sec.regions)
      for (const auto& w : region) {
        const Vector3d p = sec.origin + sec.u * w.x() + sec.v * w.y();
        reach = std::max(reach, dir * (stack.normal.dot(p - stack.origin) - s0));
      }
  return reach;
}

// At the layer itself: how many sections' lines cross its contours, and the
// RMS distance between the contours' interval ends and the nearest section
// end on the same side (mm).
std::pair<int, EndAgreement> end_layer_agreement(const ContourStack& stack,
                                                 const StackLayer& layer) {
  const double s0 = layer.position_mm;
  int crossing = 0;
  double sum2 = 0;
  EndAgreement a;
  for (const auto& sec : stack.long_axis) {
    const LevelLine line = level_line(stack, sec, s0);
    if (!line.valid) continue;
    const auto se = section_ends(stack, sec, line, s0);
    bool any = false;
    for (const auto& c : layer.contours)
      for (const End& e : contour_ends(c, arc_lengths(c), line)) {
        any = true;
        double best = std::numeric_limits<double>::infinity();
        for (const End& f : se)
          if (f.entering == e.entering) best = std::min(best, std::abs(f.tau - e.tau));
        ++a.ends;
        if (std::isfinite(best)) {
          sum2 += best * best;
        } else {
          ++a.unmatched;  // the section does not reach the end layer there
        }
      }
    crossing += any;
  }
  const int matched = a.ends - a.unmatched;
  a.rms_mm = matched > 0 ? std::sqrt(sum2 / matched) : 0.0;
  return {crossing, a};
}

// The largest inscribed radius of a contour, for walls that have ended (mm).
double inscribed_radius(const Polygon2& c, double grid_mm) {
  Vector2d lo = c.front(), hi = c.front();
  for (const auto& w : c) {
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  double inscribed = 0;
  for (double v : signed_distance_grid({c}, lo, hi, grid_mm).values)
    inscribed = std::max(inscribed, -v);
  return inscribed;
}

using Samples = std::vector<std::pair<double, double>>;  // (arc length, displacement), sorted

// Per level, the displacement samples along contour c: where a section's
// line crosses c, the signed distance of the nearest section end on the
// same side; a wall that has ended closes at 45 deg from the level below,
// down to minus the inscribed radius. `grow` gets the largest displacement.
std::vector<Samples> displacement_samples(const ContourStack& stack, const Polygon2& c,
                                          const std::vector<double>& heights,
                                          const std::vector<ExtensionLevel>& levels,
                                          const LongAxisExtensionParams& params, double& grow) {
  const std::vector<double> arc = arc_lengths(c);
  const double inscribed = inscribed_radius(c, params.grid_mm);
  std::vector<Samples> samples(heights.size());
  grow = 0;
  for (std::size_t li = 0; li < heights.size(); ++li) {
    const double h = heights[li], s = levels[li].position_mm;
    // A wall inclined up to 72 deg from the axis moves 3 mm in-plane per
    // mm of height; farther, the nearest section end is another wall's.
    const double max_move = 3.0 * h + 2.0;
    for (const auto& sec : stack.long_axis) {
      const LevelLine line = level_line(stack, sec, s);
      if (!line.valid) continue;
      const auto ce = contour_ends(c, arc, line);
      if (ce.empty()) continue;
      const auto se = section_ends(stack, sec, line, s);
      for (const End& e : ce) {
        double best = std::numeric_limits<double>::infinity(), tau = 0;
        for (const End& f : se)
          if (f.entering == e.entering && std::abs(f.tau - e.tau) < best) {
            best = std::abs(f.tau - e.tau);
            tau = f.tau;
          }
        double delta = -inscribed;
        if (best <= max_move)
          delta = signed_distance(c, line.w0 + tau * line.t);
        else if (li > 0 && !samples[li - 1].empty())
          delta = std::max(-inscribed,
                           interpolate(samples[li - 1], e.arc, arc.back()) - params.step_mm);
        samples[li].emplace_back(e.arc, delta);
        grow = std::max(grow, delta);
      }
    }
    std::sort(samples[li].begin(), samples[li].end());
  }
  return samples;
}

// The levels' regions of contour c, each within the one below it (a level
// above the first never reaches beyond the level under it: the base and the
// apex narrow toward their end); one region per level, the largest: a level
// that splits or keeps a small island would join its neighbours by handles.
void add_level_regions(const Polygon2& c, const std::vector<Samples>& samples, double grow,
                       const LongAxisExtensionParams& params, std::vector<ExtensionLevel>& out) {
  const std::vector<double> arc = arc_lengths(c);
  const ContourField field(c, arc, grow, params.grid_mm);
  ScalarGrid2 level_grid = field.grid, below;
  for (std::size_t li = 0; li < samples.size(); ++li) {
    if (samples[li].empty()) break;
    for (std::size_t v = 0; v < level_grid.values.size(); ++v) {
      level_grid.values[v] =
          field.grid.values[v] - interpolate(samples[li], field.foot[v], arc.back());
      if (li > 0) level_grid.values[v] = std::max(level_grid.values[v], below.values[v]);
    }
    below = level_grid;
    Polygon2 largest;
    double largest_area = 0;
    for (auto& poly :
         iso_contours(level_grid, 0.0, /*inside_below=*/true, params.grid_mm * params.grid_mm)) {
      const double a = signed_area(poly);  // holes (clockwise) are never the largest
      if (a > largest_area) {
        largest_area = a;
        largest = std::move(poly);
      }
    }
    if (largest_area > 0) {
      Polygon2 r = resample_spacing(largest, params.resample_spacing_mm);
      if (r.size() >= 3) out[li].contours.push_back(std::move(r));
    }
  }
}

}  // namespace

std::vector<ExtensionLevel> long_axis_extension(const ContourStack& stack, std::size_t k, int dir,
                                                const LongAxisExtensionParams& params,
                                                EndAgreement* agreement) {
  std::vector<ExtensionLevel> out;
  if (agreement) *agreement = {};
  if (stack.long_axis.empty() || k >= stack.layers.size()) return out;
  const StackLayer& layer = stack.layers[k];
  const double s0 = layer.position_mm;
  const double reach = section_reach(stack, s0, dir);
  if (std::min(reach, params.max_height_mm) < params.step_mm) return out;
  // At least two sections' lines cross the layer's contours at the layer,
  // and there the sections' interval ends meet the contours'.
  auto [crossing, a] = end_layer_agreement(stack, layer);
  if (crossing < 2) return out;
  a.refused = a.unmatched > 0 || a.rms_mm > params.max_end_disagreement_mm;
  if (agreement) *agreement = a;
  if (a.refused) return out;

  std::vector<double> heights;
  const double top = std::min(reach, params.max_height_mm);
  for (double h = params.step_mm; h <= top + 1e-9; h += params.step_mm) heights.push_back(h);
  out.resize(heights.size());
  for (std::size_t i = 0; i < heights.size(); ++i) out[i].position_mm = s0 + dir * heights[i];
  for (const auto& c : layer.contours) {
    double grow = 0;
    const auto samples = displacement_samples(stack, c, heights, out, params, grow);
    add_level_regions(c, samples, grow, params, out);
  }
  // The levels up to the first empty one.
  std::size_t keep = 0;
  while (keep < out.size() && !out[keep].contours.empty()) ++keep;
  out.resize(keep);
  return out;
}

}  // namespace rvbench::recon
