#pragma once
// Improved Laplacian smoothing ("HC" algorithm) of Vollmer, Mencl and
// Mueller, "Improved Laplacian smoothing of noisy surface meshes" (1999).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recon/diagnostics.h"
#include "recon/params/surface_params.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

/// Per iteration: p_i = mean of the neighbours of q_i (umbrella operator);
/// b_i = p_i - (alpha o_i + (1 - alpha) q_i); q_i <- p_i - (beta b_i +
/// (1 - beta) mean of b_j over the neighbours j). Topology is unchanged.
/// Vertices with fixed[i] != 0 keep their positions but still act as
/// neighbours; `fixed` is empty (nothing fixed) or has one entry per vertex.
/// Throws InvalidInputError for parameters outside their ranges or a `fixed`
/// of the wrong size.
void hc_laplacian_smooth(TriangleMesh& mesh, const HcSmoothingParams& params = {},
                         const std::vector<std::uint8_t>& fixed = {});

/// HC smoothing that never introduces self-intersections. Thin wedges (the
/// RV's septal insertions, where free wall and septum meet at a small angle)
/// fold through themselves under any umbrella operator once the sheets are
/// closer than an edge length. The rule, applied to a self-intersection-free
/// closed 2-manifold:
///  1. smooth every vertex; if no face pair intersects, done;
///  2. otherwise freeze the vertices of every intersecting face and their
///     neighbours within `freeze_rings` rings (growing by one ring per
///     round), and smooth again from the input with them fixed;
///  3. after `max_rounds` passes, halve the iterations (keeping the frozen
///     set) until clean; at 0 iterations the input is returned unchanged.
/// Deterministic: the frozen set depends only on the mesh.
SmoothingStats hc_smooth_intersection_free(TriangleMesh& mesh, const HcSmoothingParams& params = {},
                                           int freeze_rings = 2, int max_rounds = 4);

}  // namespace rvbench::recon
