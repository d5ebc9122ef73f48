#pragma once
// Improved Laplacian smoothing ("HC" algorithm) of Vollmer, Mencl and
// Mueller, "Improved Laplacian smoothing of noisy surface meshes" (1999).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

struct HcSmoothingParams {
  /// Run in reconstruct_frame.
  bool enabled = true;
  int iterations = 10;
  /// alpha: pull toward the original points o (0 = none), in [0, 1].
  double alpha = 0.0;
  /// beta: weight of a vertex's own correction against its neighbours', in [0, 1].
  double beta = 0.5;
};

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(HcSmoothingParams, enabled, iterations, alpha, beta)

/// Per iteration: p_i = mean of the neighbours of q_i (umbrella operator);
/// b_i = p_i - (alpha o_i + (1 - alpha) q_i); q_i <- p_i - (beta b_i +
/// (1 - beta) mean of b_j over the neighbours j). Topology is unchanged.
/// Vertices with fixed[i] != 0 keep their positions but still act as
/// neighbours; `fixed` is empty (nothing fixed) or has one entry per vertex.
/// Throws InvalidInputError for parameters outside their ranges or a `fixed`
/// of the wrong size.
void hc_laplacian_smooth(TriangleMesh& mesh, const HcSmoothingParams& params = {},
                         const std::vector<std::uint8_t>& fixed = {});

/// How intersection-free smoothing went (see hc_smooth_intersection_free).
struct SafeSmoothingResult {
  int iterations = 0;       ///< Iterations applied (the request, or fewer after the fallback).
  int rounds = 0;           ///< Smoothing passes run (1 when the first pass was clean).
  int frozen_vertices = 0;  ///< Vertices kept at their input positions.
  int self_intersection_checks = 0;
};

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
SafeSmoothingResult hc_smooth_intersection_free(TriangleMesh& mesh,
                                                const HcSmoothingParams& params = {},
                                                int freeze_rings = 2, int max_rounds = 4);

}  // namespace rvbench::recon
