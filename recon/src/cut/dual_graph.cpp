#include "cut/dual_graph.h"

#include <maxflow.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <optional>

#include "boundary.h"
#include "rvbench/errors.h"

namespace rvbench::recon {
using detail::kFace;
using detail::squared;
using Eigen::Vector3d;

namespace {

struct Cloud {
  const std::vector<Vector3d>* pts;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*pts)[i][static_cast<int>(d)];
  }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3>;

// Points bucketed in a uniform grid (counting sort), for nearest-point
// queries with a known upper bound on the distance: only the cells that
// meet the ball of that radius are scanned, so the answer is exact.
class PointGrid {
 public:
  PointGrid(const std::vector<Vector3d>& points, double cell) {
    lo_ = Vector3d::Constant(1e300);
    Vector3d hi = Vector3d::Constant(-1e300);
    for (const auto& p : points) {
      lo_ = lo_.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Vector3d extent = hi - lo_;
    cell_ = cell;
    // At most ~4M cells.
    while ((std::floor(extent.x() / cell_) + 1) * (std::floor(extent.y() / cell_) + 1) *
               (std::floor(extent.z() / cell_) + 1) >
           4e6)
      cell_ *= 1.5;
    for (int a = 0; a < 3; ++a) n_[a] = static_cast<int>(std::floor(extent[a] / cell_)) + 1;
    start_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2] + 1, 0);
    std::vector<std::size_t> of(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      of[i] = index(coord(points[i], 0), coord(points[i], 1), coord(points[i], 2));
      ++start_[of[i] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    // The points themselves in cell order: a query reads each cell's
    // points from one contiguous run instead of through an index.
    members_.resize(points.size());
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < points.size(); ++i) members_[fill[of[i]]++] = points[i];
  }
  double cell() const { return cell_; }
  /// Squared distance from x to the nearest point, given that one lies
  /// within sqrt(bound2) (inclusive).
  double nearest2(const Vector3d& x, double bound2) const {
    const double r = std::sqrt(bound2);
    int a0[3], a1[3];
    for (int a = 0; a < 3; ++a) {
      a0[a] = std::max(0, static_cast<int>(std::floor((x[a] - r - lo_[a]) / cell_)));
      a1[a] = std::min(n_[a] - 1, static_cast<int>(std::floor((x[a] + r - lo_[a]) / cell_)));
    }
    double best = bound2;
    for (int i = a0[0]; i <= a1[0]; ++i)
      for (int j = a0[1]; j <= a1[1]; ++j)
        for (int k = a0[2]; k <= a1[2]; ++k) {
          const std::size_t c = index(i, j, k);
          for (std::size_t m = start_[c]; m < start_[c + 1]; ++m)
            best = std::min(best, squared(x, members_[m]));
        }
    return best;
  }

 private:
  int coord(const Vector3d& p, int a) const {
    return std::clamp(static_cast<int>(std::floor((p[a] - lo_[a]) / cell_)), 0, n_[a] - 1);
  }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(i) * static_cast<std::size_t>(n_[1]) +
            static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(n_[2]) +
           static_cast<std::size_t>(k);
  }
  Vector3d lo_;
  double cell_ = 1;
  int n_[3] = {1, 1, 1};
  std::vector<std::size_t> start_;
  std::vector<Vector3d> members_;
};

// A nanoflann result set that keeps only the smallest squared distance.
struct Nearest {
  double best;
  bool full() const { return true; }
  bool addPoint(double d2, unsigned int) {
    best = std::min(best, d2);
    return true;
  }
  double worstDist() const { return best; }
};

}  // namespace

// Squared distance to the nearest data point, one lying within sqrt(bound2):
// within three grid cells the uniform grid answers, beyond that (facets near
// the padded box) the k-d tree, pruned by the bound. Both are exact and give
// the same value. (A greedy descent on the Delaunay graph is exact too but
// was 10x slower: cap and apex vertices have thousands of neighbours.)
struct DualGraph::NearestPoint {
  NearestPoint(std::vector<Vector3d> points, double cell)
      : data(std::move(points)), cloud{&data}, grid(data, cell) {}
  double nearest2(const Vector3d& x, double bound2) {
    if (bound2 <= 9 * grid.cell() * grid.cell()) return grid.nearest2(x, bound2);
    if (!tree) {
      tree.emplace(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(12));
      tree->buildIndex();
    }
    Nearest rs{bound2};
    tree->findNeighbors(rs, x.data(), nanoflann::SearchParams());
    return rs.best;
  }
  std::vector<Vector3d> data;
  Cloud cloud;
  PointGrid grid;
  std::optional<KdTree> tree;  // built on the first query beyond the grid's reach
};

DualGraph::DualGraph(const CutDomain& domain, const TetMesh& mesh, const Terminals& terminals,
                     double alpha_mm)
    : alpha_mm_(alpha_mm) {
  const std::vector<Vector3d>& pts = domain.points;
  const std::size_t T = mesh.tets.size();
  const auto& fixed = terminals.fixed;
  facets_.reserve(2 * T);
  for (std::size_t t = 0; t < T; ++t)
    for (int j = 0; j < 4; ++j) {
      const int n = mesh.neighbors[t][static_cast<std::size_t>(j)];
      if (n <= static_cast<int>(t)) continue;  // hull face, or counted from the other side
      const auto& tet = mesh.tets[t];
      const std::array<int, 3> corner{tet[kFace[j][0]], tet[kFace[j][1]], tet[kFace[j][2]]};
      const Vector3d& a = pts[static_cast<std::size_t>(corner[0])];
      const Vector3d& b = pts[static_cast<std::size_t>(corner[1])];
      const Vector3d& c = pts[static_cast<std::size_t>(corner[2])];
      DualFacet f{static_cast<int>(t),
                  n,
                  0.5 * (b - a).cross(c - a).norm(),
                  (a + b + c) / 3.0,
                  std::numeric_limits<double>::infinity(),
                  fixed[t] != 0 && fixed[t] == fixed[static_cast<std::size_t>(n)]};
      for (int v : corner)
        if (static_cast<std::size_t>(v) < domain.data_count)
          f.bound2 = std::min(f.bound2, squared(f.centroid, pts[static_cast<std::size_t>(v)]));
      facets_.push_back(f);
    }
  // Cell size: the median bound, so that most queries scan a 2x2x2 block.
  double cell = 1.0;
  {
    std::vector<double> b;
    for (std::size_t i = 0; i < facets_.size(); i += 16)
      if (std::isfinite(facets_[i].bound2)) b.push_back(facets_[i].bound2);
    if (!b.empty()) {
      std::nth_element(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(b.size() / 2), b.end());
      cell = std::max(2 * std::sqrt(b[b.size() / 2]), 1e-3);
    }
  }
  nearest_ = std::make_unique<NearestPoint>(
      std::vector<Vector3d>(pts.begin(),
                            pts.begin() + static_cast<std::ptrdiff_t>(domain.data_count)),
      cell);
  // Most held facets lie in the padded box, far from the data, where d_f
  // costs most (about 70 % of the facets of a cohort frame): they wait.
  capacity_.assign(facets_.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < facets_.size(); ++i) {
    if (facets_[i].held) continue;
    const DualFacet& f = facets_[i];
    capacity_[i] = (std::sqrt(nearest_->nearest2(f.centroid, f.bound2)) + alpha_mm_) * f.area;
  }
}

DualGraph::~DualGraph() = default;

double DualGraph::distance_to_data(const Vector3d& x, double bound2) {
  return std::sqrt(nearest_->nearest2(x, bound2));
}

double DualGraph::energy(const std::vector<std::uint8_t>& inside) {
  double e = 0;
  for (std::size_t i = 0; i < facets_.size(); ++i) {
    const DualFacet& f = facets_[i];
    if (inside[static_cast<std::size_t>(f.t)] == inside[static_cast<std::size_t>(f.n)]) continue;
    if (std::isnan(capacity_[i]))
      capacity_[i] = (distance_to_data(f.centroid, f.bound2) + alpha_mm_) * f.area;
    e += capacity_[i];
  }
  return e;
}

MinCut solve_min_cut(const DualGraph& graph, const Terminals& terminals) {
  using Graph = maxflow::Graph_DDD;
  const std::size_t T = terminals.fixed.size();
  Graph g(static_cast<int>(T), static_cast<int>(2 * T));
  g.add_node(static_cast<int>(T));
  MinCut cut;
  // An edge between two tets held to the same terminal is never cut, and
  // the labels (the nodes the source reaches at the end) do not depend on
  // it: it is left out of the graph.
  double total_capacity = 0;
  const auto& facets = graph.facets();
  for (std::size_t i = 0; i < facets.size(); ++i) {
    if (facets[i].held) continue;
    const double c = graph.capacity(i);
    g.add_edge(facets[i].t, facets[i].n, c, c);
    total_capacity += c;
    ++cut.graph_edges;
  }
  const double inf = 1e3 * (total_capacity + 1.0);
  for (std::size_t t = 0; t < T; ++t) {
    if (terminals.fixed[t] > 0) {
      g.add_tweights(static_cast<int>(t), inf, 0);
      ++cut.source_tets;
    } else if (terminals.fixed[t] < 0) {
      g.add_tweights(static_cast<int>(t), 0, inf);
      ++cut.sink_tets;
    }
  }
  if (cut.source_tets == 0)
    throw AlgorithmError("graph cut: no tetrahedron is constrained inside (no contour face)");
  cut.flow = g.maxflow();
  cut.inside.assign(T, 0);
  for (std::size_t t = 0; t < T; ++t)
    cut.inside[t] = g.what_segment(static_cast<int>(t)) == Graph::SOURCE ? 1 : 0;
  return cut;
}

}  // namespace rvbench::recon
