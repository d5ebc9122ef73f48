#pragma once
// Delaunay tetrahedralisation of a point set behind one function.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "recon/params/graph_cut_params.h"

namespace rvbench::recon {

/// Tetrahedra over the input points (indices into them, no Steiner points).
/// neighbors[t][j] is the tetrahedron sharing the face opposite corner j of
/// t, or -1 on the convex hull (TetGen's convention).
struct TetMesh {
  std::vector<std::array<int, 4>> tets;
  std::vector<std::array<int, 4>> neighbors;
};

/// Delaunay tetrahedralisation. Precondition: no duplicate points (callers
/// merge them). Throws AlgorithmError with TetGen's failure reason (TetGen
/// throws int codes: 1 memory, 2 internal, 3 self-intersection, 4 small
/// feature, 5 close facets, 10 input) or when the points are coplanar.
/// Safe to call from several threads: TetGen keeps global state per call
/// (its predicates' filter bounds), so TetGen calls are serialised; CGAL
/// calls run concurrently.
TetMesh delaunay_tetrahedralize(const std::vector<Eigen::Vector3d>& points,
                                DelaunayBackend backend);

}  // namespace rvbench::recon
