#pragma once
// Private to the cut stages: the boundary of a labelled tetrahedral mesh.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "cut/delaunay.h"

namespace rvbench::recon::detail {

/// Corners of face j of a tetrahedron (the face opposite corner j), ordered
/// so that the face's normal by the right-hand rule points away from corner j
/// for a positively oriented tetrahedron.
inline constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

/// Squared distance, summed as nanoflann's L2_Simple_Adaptor sums it (so
/// that a bound and a k-d tree's answer round alike).
inline double squared(const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  const double dx = p.x() - q.x(), dy = p.y() - q.y(), dz = p.z() - q.z();
  return dx * dx + dy * dy + dz * dz;
}

/// A face between an inside tet and an outside tet (or the hull).
struct BoundaryFace {
  std::array<int, 3> v;  ///< Oriented outward (from the inside tet).
  int inside_tet;
};

/// Connected components, through shared faces, of the tets labelled `label`.
/// Returns #T component ids (-1 for tets of the other label); `count` gets
/// the number of components.
std::vector<int> components(const TetMesh& mesh, const std::vector<std::uint8_t>& inside,
                            std::uint8_t label, int& count);

/// The faces between inside and outside tets, oriented outward by CGAL's
/// exact orientation predicate on `points` (#N by 3, indexed by the mesh).
std::vector<BoundaryFace> boundary_faces(const TetMesh& mesh,
                                         const std::vector<std::uint8_t>& inside,
                                         const std::vector<Eigen::Vector3d>& points);

/// Genus of a closed, connected, manifold boundary: (2 - V + E - F) / 2.
int boundary_genus(const std::vector<BoundaryFace>& faces);

/// Where the boundary is not a 2-manifold: the edges not shared by exactly
/// two faces are appended to `bad_edges`; `bad_vertices` is set to the
/// vertices with more than one fan.
void non_manifold(const std::vector<BoundaryFace>& faces,
                  std::vector<std::pair<int, int>>& bad_edges, std::vector<int>& bad_vertices);

}  // namespace rvbench::recon::detail
