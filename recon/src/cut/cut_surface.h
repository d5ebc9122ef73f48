#pragma once
// Stage "surface": the triangles between the inside and outside tets.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "cut/delaunay.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

/// The faces between tets labelled inside (`inside`, #T, 1 inside) and the
/// others, oriented from inside to outside (exact orientation predicate),
/// as a compact triangle mesh over the used `points` (#N by 3, mm).
/// Throws AlgorithmError when no face separates the labels.
TriangleMesh extract_cut_surface(const TetMesh& mesh, const std::vector<std::uint8_t>& inside,
                                 const std::vector<Eigen::Vector3d>& points);

}  // namespace rvbench::recon
