// CGAL Delaunay_triangulation_3 backend, and backend selection.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <unordered_map>

#include "cut/delaunay.h"
#include "recon/params/graph_cut_params.h"
#include "rvbench/errors.h"
#include "rvbench/json_fields.h"

namespace rvbench::recon {

TetMesh tetgen_delaunay(const std::vector<Eigen::Vector3d>& points);

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb>;
using Dt = CGAL::Delaunay_triangulation_3<K, Tds>;

TetMesh cgal_delaunay(const std::vector<Eigen::Vector3d>& points) {
  std::vector<std::pair<K::Point_3, int>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    input.emplace_back(K::Point_3(points[i].x(), points[i].y(), points[i].z()),
                       static_cast<int>(i));
  Dt dt(input.begin(), input.end());
  if (dt.dimension() < 3) throw AlgorithmError("Delaunay: the points are coplanar");
  std::unordered_map<Dt::Cell_handle, int> index;
  int n = 0;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) index[c] = n++;
  TetMesh m;
  m.tets.resize(static_cast<std::size_t>(n));
  m.neighbors.resize(static_cast<std::size_t>(n));
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    const auto t = static_cast<std::size_t>(index[c]);
    for (int j = 0; j < 4; ++j) {
      m.tets[t][static_cast<std::size_t>(j)] = c->vertex(j)->info();
      const auto nb = c->neighbor(j);
      m.neighbors[t][static_cast<std::size_t>(j)] = dt.is_infinite(nb) ? -1 : index[nb];
    }
  }
  return m;
}
}  // namespace

TetMesh delaunay_tetrahedralize(const std::vector<Eigen::Vector3d>& points,
                                DelaunayBackend backend) {
  if (points.size() < 4) throw AlgorithmError("Delaunay: fewer than 4 points");
  // TetGen's Hilbert sort never returns on a NaN coordinate.
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite())
      throw InvalidInputError("Delaunay: point " + std::to_string(i) + " of " +
                              std::to_string(points.size()) + " has a non-finite coordinate");
  return backend == DelaunayBackend::TetGen ? tetgen_delaunay(points) : cgal_delaunay(points);
}

}  // namespace rvbench::recon
