#pragma once
// Section II.D: remeshing by edge split, collapse and flip toward a target
// edge length with tangential relaxation and projection onto the input
// surface (Botsch and Kobbelt 2004; CGAL's isotropic remeshing).
#include <vector>

#include "metrics/mesh.h"

namespace rvbench::recon {

struct RemeshParams {
  bool enabled = true;
  double target_edge_mm = 2.0;
  int iterations = 5;
  int relaxation_steps = 3;
};

/// Isotropic remeshing of a closed triangle mesh. Throws InvalidInputError
/// for an empty mesh or non-positive target; AlgorithmError when the input
/// is not a valid polygon mesh.
TriangleMesh isotropic_remesh(const TriangleMesh& mesh, const RemeshParams& params = {});

/// Union of closed meshes (CGAL corefinement), for combining reconstruction
/// groups into one model. Throws AlgorithmError when corefinement fails.
TriangleMesh mesh_union(const std::vector<TriangleMesh>& meshes);

}  // namespace rvbench::recon
