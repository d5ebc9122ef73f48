#pragma once
// reconstruct_frame's stages up to the dense point sets, for the tests and
// benchmarks that start from them.
#include <vector>

#include "points/point_set.h"
#include "recon/params.h"
#include "rvbench/contours.h"

namespace rvbench::recon {

/// The dense point sets (stage "points") of every non-empty group of a
/// frame, with the breath-hold correction and base end reconstruct_frame uses.
std::vector<DensePointSet> frame_point_sets(const ContourSet& contours, int frame_index,
                                            const ReconParams& params);
/// With the default parameters.
std::vector<DensePointSet> frame_point_sets(const ContourSet& contours, int frame_index);

}  // namespace rvbench::recon
