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

/// Isotropic remeshing of a closed triangle mesh. Faces with kept[f] != 0
/// are left as they are (`kept` is empty or has one entry per triangle); the
/// border between kept and remeshed faces is a constraint that may be split
/// but not moved. With kept_target_mm > 0 the kept faces with kept[f] == 1
/// are remeshed afterwards on their own toward that (finer) edge length,
/// and those with kept[f] == 3 toward half of it, without tangential
/// relaxation (see the .cpp: CGAL issue #7345); those with kept[f] == 2
/// stay as they are. Throws
/// InvalidInputError for an empty mesh, a non-positive target or a `kept`
/// of the wrong size; AlgorithmError when the input is not a valid polygon
/// mesh. `from_kept`, when not null, receives one entry per output triangle:
/// 1 where it lies in the kept region, else 0.
TriangleMesh isotropic_remesh(const TriangleMesh& mesh, const RemeshParams& params = {},
                              const std::vector<std::uint8_t>& kept = {}, double kept_target_mm = 0,
                              std::vector<std::uint8_t>* from_kept = nullptr);

/// How intersection-free remeshing went (see isotropic_remesh_intersection_free).
struct SafeRemeshResult {
  TriangleMesh mesh;
  MeshValidity validity;  ///< check_validity of `mesh` when remeshed (valid), else default.
  RemeshStats stats;
};

/// Remeshing that never introduces self-intersections. Where two sheets are
/// closer than about the target edge (thin wedges), collapses and
/// projections can push one through the other. The rule, for a closed,
/// self-intersection-free 2-manifold input:
///  1. remesh everything; if the result is valid (closed, manifold, outward,
///     no degenerate faces, no self-intersections), done;
///  2. otherwise keep every input face with a vertex within `keep_radius`
///     of a vertex of an intersecting (or degenerate) output face out of
///     the main pass, starting at 2 target edges and growing by half per
///     round, and remesh again: the rest toward the target, the kept faces
///     on their own at half the target edge (a thin wedge tolerates shorter
///     edges; refined_kept = true). If that fails and refined faces took
///     part in the failure, the kept faces near the refined faces that
///     intersect (within one target edge) are refined at a quarter of the
///     target instead, and where those fail too left unrefined, the pass
///     repeated each time, up to three times; then the pass without refining any kept
///     face (they stay the cut facets, the triangles most likely below 10
///     degrees); when the main pass failed, the next round;
///  3. after `max_rounds` rounds, return the input (remeshed = false).
/// A remeshing exception (the input is not a valid halfedge mesh) counts as
/// a failed pass without a location and ends the attempts.
/// max_rounds 6: the real dense case's frame 23 with the valve-plane sweep
/// on (points.sweep_slope 2) needs 5 (the keep radius grows to 10 target
/// edges); no shipped study's default frame needs more than 4.
SafeRemeshResult isotropic_remesh_intersection_free(const TriangleMesh& mesh,
                                                    const RemeshParams& params = {},
                                                    int max_rounds = 6);

/// Union of closed meshes (CGAL corefinement), for combining reconstruction
/// groups into one model. Throws AlgorithmError when corefinement fails.
TriangleMesh mesh_union(const std::vector<TriangleMesh>& meshes);

}  // namespace rvbench::recon
