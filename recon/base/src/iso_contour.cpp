#include "rvbench/iso_contour.h"

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFlyingEdges2D.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStripper.h>

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>

#include "rvbench/errors.h"

namespace rvbench {

namespace {

// Boundary samples at most `step` apart along every edge (each edge's own
// start vertex included), for exact nearest-edge queries: checking the edge
// of a sample and the edge before it (the sample may be their shared
// vertex) covers every edge that sample lies on.
struct BoundarySamples {
  std::vector<Eigen::Vector2d> points;
  std::vector<std::pair<std::size_t, std::size_t>> edge;  ///< (polygon, edge starting at vertex)
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return points[i][static_cast<int>(d)];
  }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using SampleTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, BoundarySamples>,
                                        BoundarySamples, 2>;

// Squared distance from q to edge i of p, as distance_to_boundary() computes it.
double edge_distance2(const Eigen::Vector2d& q, const Polygon2& p, std::size_t i) {
  return squared_distance_to_segment(q, p[i], p[(i + 1) % p.size()]);
}

}  // namespace

ScalarGrid2 grid_covering(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double h,
                          double fill) {
  if (!(h > 0)) throw InvalidInputError("signed_distance_grid: spacing must be > 0");
  ScalarGrid2 g;
  g.origin = lo;
  g.spacing = {h, h};
  g.nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h)) + 1;
  g.ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h)) + 1;
  g.values.assign(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny), fill);
  return g;
}

ScalarGrid2 signed_distance_grid(const std::vector<Polygon2>& polys, const Eigen::Vector2d& lo,
                                 const Eigen::Vector2d& hi, double h) {
  ScalarGrid2 g = grid_covering(lo, hi, h, 1e300);
  const std::size_t N = g.values.size();
  // Inside any polygon (even-odd per polygon), row by row: the crossings of
  // each edge with the row, computed as point_in_polygon() does, sorted;
  // a cell is inside where an odd number of them lie to its right.
  std::vector<char> inside(N, 0);
  std::vector<double> crossings;
  for (const auto& p : polys) {
    if (p.size() < 3) continue;
    for (int j = 0; j < g.ny; ++j) {
      const double y = lo.y() + j * h;
      crossings.clear();
      for (std::size_t i = 0, k = p.size() - 1; i < p.size(); k = i++) {
        const auto& a = p[i];
        const auto& b = p[k];
        if ((a.y() > y) != (b.y() > y)) crossings.push_back(edge_crossing_x(a, b, y));
      }
      if (crossings.empty()) continue;
      std::sort(crossings.begin(), crossings.end());
      for (int i = 0; i < g.nx; ++i) {
        const double x = lo.x() + i * h;
        const auto right =
            crossings.end() - std::upper_bound(crossings.begin(), crossings.end(), x);
        if (right % 2 == 1)
          inside[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
                 static_cast<std::size_t>(i)] = 1;
      }
    }
  }
  // Distance to the nearest edge of any polygon.
  BoundarySamples samples;
  const double step = h;
  for (std::size_t pi = 0; pi < polys.size(); ++pi) {
    const auto& p = polys[pi];
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector2d a = p[i], b = p[(i + 1) % p.size()];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
      for (int k = 0; k < n; ++k) {
        samples.points.push_back(a + (b - a) * (static_cast<double>(k) / n));
        samples.edge.emplace_back(pi, i);
      }
    }
  }
  if (samples.points.empty()) return g;
  SampleTree tree(2, samples, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  std::vector<std::pair<unsigned, double>> near;
  for (int j = 0; j < g.ny; ++j) {
    // The sample whose edges were nearest to the previous cell of the row:
    // its edges bound the next cell's distance (within a cell of it, so the
    // radius search stays tight) without a nearest-neighbour search.
    std::size_t previous = 0;
    for (int i = 0; i < g.nx; ++i) {
      const Eigen::Vector2d q = lo + Eigen::Vector2d(i * h, j * h);
      auto edges_of = [&](std::size_t sample) {
        const auto [pi, e] = samples.edge[sample];
        const auto& p = polys[pi];
        return std::min(edge_distance2(q, p, e),
                        edge_distance2(q, p, (e + p.size() - 1) % p.size()));
      };
      if (i == 0) {
        unsigned nearest = 0;
        double nearest2 = 0;
        tree.knnSearch(q.data(), 1, &nearest, &nearest2);
        previous = nearest;
      }
      double best = edges_of(previous);
      // Any upper bound will do: a closer edge has its nearest point to q
      // within step / 2 of one of its samples (or at a vertex, itself a
      // sample), so that sample lies within sqrt(best + step^2 / 4) of q.
      near.clear();
      tree.radiusSearch(q.data(), (best + 0.25 * step * step) * (1 + 1e-12) + 1e-18, near,
                        nanoflann::SearchParams(32, 0, false));
      for (const auto& hit : near) {
        const double d2 = edges_of(hit.first);
        if (d2 < best) {
          best = d2;
          previous = hit.first;
        }
      }
      const std::size_t c = static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) +
                            static_cast<std::size_t>(i);
      const double d = std::sqrt(best);
      g.values[c] = inside[c] ? -d : d;
    }
  }
  return g;
}

namespace {

// The stripper may leave one closed iso-line as several polylines that end
// on the same points (seen: a loop of 3512 segments as two halves): open
// polylines are chained at shared end points, so that only lines that
// really end (at the border) stay open.
std::vector<std::vector<vtkIdType>> joined_polylines(vtkPolyData* lines) {
  std::vector<std::vector<vtkIdType>> chains;
  vtkNew<vtkIdList> ids;
  lines->GetLines()->InitTraversal();
  while (lines->GetLines()->GetNextCell(ids)) {
    std::vector<vtkIdType> c(static_cast<std::size_t>(ids->GetNumberOfIds()));
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k)
      c[static_cast<std::size_t>(k)] = ids->GetId(k);
    if (c.size() >= 2) chains.push_back(std::move(c));
  }
  std::vector<char> merged(chains.size(), 0);
  for (std::size_t a = 0; a < chains.size(); ++a) {
    if (merged[a]) continue;
    for (bool grew = true; grew && chains[a].front() != chains[a].back();) {
      grew = false;
      for (std::size_t b = 0; b < chains.size() && !grew; ++b) {
        if (b == a || merged[b]) continue;
        auto& ca = chains[a];
        auto& cb = chains[b];
        if (cb.back() == ca.back()) std::reverse(cb.begin(), cb.end());
        if (cb.front() == ca.back()) {
          ca.insert(ca.end(), cb.begin() + 1, cb.end());
        } else {
          if (cb.front() == ca.front()) std::reverse(cb.begin(), cb.end());
          if (cb.back() != ca.front()) continue;
          ca.insert(ca.begin(), cb.begin(), cb.end() - 1);
        }
        merged[b] = 1;
        grew = true;
      }
    }
  }
  std::vector<std::vector<vtkIdType>> kept;
  for (std::size_t a = 0; a < chains.size(); ++a)
    if (!merged[a]) kept.push_back(std::move(chains[a]));
  return kept;
}

// Whether the region (values below `level` with inside_below, else above)
// lies left of `loop`: every edge votes, weighted by its length, with a
// probe just to its left (one probe beside one tiny edge could land on the
// wrong side).
bool region_on_left(const Polygon2& loop, const ScalarGrid2& g, double level, bool inside_below) {
  const double probe_step = 0.05 * std::min(g.spacing.x(), g.spacing.y());
  auto at = [&](int i, int j) { return g.values[static_cast<std::size_t>(j) * g.nx + i]; };
  auto sample = [&](const Eigen::Vector2d& q) {
    const double fx = (q.x() - g.origin.x()) / g.spacing.x(),
                 fy = (q.y() - g.origin.y()) / g.spacing.y();
    const int i0 = std::clamp(static_cast<int>(std::floor(fx)), 0, g.nx - 2);
    const int j0 = std::clamp(static_cast<int>(std::floor(fy)), 0, g.ny - 2);
    const double tx = fx - i0, ty = fy - j0;
    return (1 - tx) * (1 - ty) * at(i0, j0) + tx * (1 - ty) * at(i0 + 1, j0) +
           (1 - tx) * ty * at(i0, j0 + 1) + tx * ty * at(i0 + 1, j0 + 1);
  };
  double vote = 0;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const Eigen::Vector2d a = loop[k], b = loop[(k + 1) % loop.size()];
    const double len = (b - a).norm();
    if (len < 1e-6 * probe_step) continue;
    const Eigen::Vector2d left(-(b - a).y() / len, (b - a).x() / len);
    const double v = sample(0.5 * (a + b) + probe_step * left);
    const bool inside = inside_below ? v < level : v > level;
    vote += inside ? len : -len;
  }
  return vote > 0;
}

vtkSmartPointer<vtkPolyData> iso_lines(const ScalarGrid2& g, double level) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(g.nx, g.ny, 1);
  image->SetOrigin(g.origin.x(), g.origin.y(), 0);
  image->SetSpacing(g.spacing.x(), g.spacing.y(), 1);
  vtkNew<vtkDoubleArray> values;
  values->SetNumberOfTuples(static_cast<vtkIdType>(g.values.size()));
  for (std::size_t k = 0; k < g.values.size(); ++k)
    values->SetValue(static_cast<vtkIdType>(k), g.values[k]);
  image->GetPointData()->SetScalars(values);
  vtkNew<vtkFlyingEdges2D> iso;
  iso->SetInputData(image);
  iso->SetValue(0, level);
  vtkNew<vtkStripper> stripper;
  stripper->SetInputConnection(iso->GetOutputPort());
  stripper->JoinContiguousSegmentsOn();
  stripper->Update();
  return stripper->GetOutput();
}

}  // namespace

std::vector<Polygon2> iso_contours(const ScalarGrid2& g, double level, bool inside_below,
                                   double min_area) {
  if (g.nx < 2 || g.ny < 2 || g.values.size() != static_cast<std::size_t>(g.nx) * g.ny)
    throw InvalidInputError("iso_contours: grid size and value count disagree");
  const vtkSmartPointer<vtkPolyData> lines = iso_lines(g, level);
  std::vector<Polygon2> out;
  for (const auto& ids : joined_polylines(lines)) {
    const std::size_t nids = ids.size();
    if (nids < 4) continue;
    if (ids.front() != ids.back()) {
      double a[3], b[3];
      lines->GetPoint(ids.front(), a);
      lines->GetPoint(ids.back(), b);
      if (std::hypot(a[0] - b[0], a[1] - b[1]) > 1e-9) continue;  // open: touches the border
    }
    Polygon2 loop;
    for (std::size_t k = 0; k + 1 < nids; ++k) {
      double q[3];
      lines->GetPoint(ids[k], q);
      loop.emplace_back(q[0], q[1]);
    }
    loop = remove_duplicate_points(loop, 1e-9);
    if (loop.size() < 3) continue;
    // Orientation: CCW when the region is on the left.
    if (!region_on_left(loop, g, level, inside_below)) std::reverse(loop.begin(), loop.end());
    if (std::abs(signed_area(loop)) < min_area) continue;
    out.push_back(std::move(loop));
  }
  return out;
}

Polygon2 enclosed_region_outline(const Polygon2& poly) {
  constexpr double h = 0.25;
  Eigen::Vector2d lo = poly[0], hi = poly[0];
  for (const auto& q : poly) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  lo -= Eigen::Vector2d::Constant(4 * h);
  hi += Eigen::Vector2d::Constant(4 * h);
  const ScalarGrid2 g = signed_distance_grid({poly}, lo, hi, h);
  Polygon2 best;
  for (auto& loop : iso_contours(g, 0.0, true))
    if (signed_area(loop) > signed_area(best.empty() ? Polygon2{} : best) || best.empty())
      if (signed_area(loop) > 0) best = std::move(loop);
  return best;
}

}  // namespace rvbench
