#pragma once
// Improved Laplacian smoothing ("HC" algorithm) of Vollmer, Mencl and
// Mueller, "Improved Laplacian smoothing of noisy surface meshes" (1999).
#include "metrics/mesh.h"

namespace rvbench::recon {

struct HcSmoothingParams {
  int iterations = 10;
  /// alpha: pull toward the original points o (0 = none), in [0, 1].
  double alpha = 0.0;
  /// beta: weight of a vertex's own correction against its neighbours', in [0, 1].
  double beta = 0.5;
};

/// Per iteration: p_i = mean of the neighbours of q_i (umbrella operator);
/// b_i = p_i - (alpha o_i + (1 - alpha) q_i); q_i <- p_i - (beta b_i +
/// (1 - beta) mean of b_j over the neighbours j). Topology is unchanged.
/// Throws InvalidInputError for parameters outside their ranges.
void hc_laplacian_smooth(TriangleMesh& mesh, const HcSmoothingParams& params = {});

}  // namespace rvbench::recon
