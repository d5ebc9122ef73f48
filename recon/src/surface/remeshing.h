#pragma once
// Section II.D: remeshing by edge split, collapse and flip toward a target
// edge length with tangential relaxation (Botsch and Kobbelt 2004; CGAL's
// isotropic remeshing).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "metrics/validity.h"
#include "recon/diagnostics.h"
#include "recon/params/surface_params.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

/// How isotropic_remesh treats each input face.
enum class FaceRemesh : std::uint8_t {
  Remesh = 0,          ///< Remeshed toward the target edge length.
  KeepThenRefine = 1,  ///< Left out of the main pass, then remeshed alone toward kept_target_mm.
  Keep = 2,            ///< Left as it is.
  KeepThenRefineHalf = 3,  ///< As KeepThenRefine, toward half of kept_target_mm.
};

/// Isotropic remeshing of a closed triangle mesh. `kept` is empty (every
/// face Remesh) or holds one FaceRemesh per triangle; the border between
/// remeshed and other faces is a constraint that may be split but not
/// moved. The kept faces' own passes (kept_target_mm > 0) run without
/// tangential relaxation (CGAL issue #7345, see the .cpp). `from_kept`, when
/// not null, receives one entry per output triangle: 1 where it lies in the
/// kept region, else 0. Throws InvalidInputError for an empty mesh, a bad
/// parameter or a `kept` of the wrong size; AlgorithmError when the input is
/// not a valid polygon mesh.
TriangleMesh isotropic_remesh(const TriangleMesh& mesh, const RemeshParams& params = {},
                              const std::vector<FaceRemesh>& kept = {}, double kept_target_mm = 0,
                              std::vector<std::uint8_t>* from_kept = nullptr);

/// How intersection-free remeshing went (see isotropic_remesh_intersection_free).
struct SafeRemeshResult {
  TriangleMesh mesh;
  MeshValidity validity;  ///< check_validity of `mesh` when remeshed (valid), else default.
  RemeshStats stats;
};

/// Remeshing that never introduces self-intersections, for a closed,
/// self-intersection-free 2-manifold: remesh everything; where the result
/// is not valid, leave the input faces near the defects out of the main pass
/// and remesh them on their own at half the target (finer, or left as cut,
/// where they fold again), widening the kept region each round; after
/// `max_rounds` rounds return the input (stats.remeshed false). The rule in
/// full: recon/docs/method.md, "Remeshing that stays valid". Deterministic.
/// Throws InvalidInputError for max_rounds < 1 or a bad parameter.
SafeRemeshResult isotropic_remesh_intersection_free(const TriangleMesh& mesh,
                                                    const RemeshParams& params = {},
                                                    int max_rounds = 6);

/// Union of closed meshes (CGAL corefinement), for combining reconstruction
/// groups into one model. Throws AlgorithmError when corefinement fails.
TriangleMesh mesh_union(const std::vector<TriangleMesh>& meshes);

}  // namespace rvbench::recon
