#pragma once
// Breath-hold misregistration between short-axis slices, estimated from
// long-axis contours. Each short-axis (SA) plane meets each long-axis (LAX)
// plane in a line; where the LAX contour crosses the SA plane, the SA
// contour should pass too. A slice acquired in another breath-hold is
// displaced in its plane: its shift is the 2D translation that brings its
// contour onto those crossing points, found by robust (Huber) point-to-line
// least squares (each crossing against the contour edge nearest to it,
// iterated), with the LAX slices as the reference. This is the
// intersection-based alignment of Lotjonen et al. (Correction of motion
// artifacts from cardiac cine magnetic resonance images, Academic Radiology
// 12(10), 2005) and Villard et al. (Correction of slice misalignment in
// multi-breath-hold cardiac MRI scans, STACOM 2016), restricted to in-plane
// translations of the SA slices.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recon/diagnostics.h"
#include "recon/params/stack_params.h"
#include "rvbench/contours.h"

namespace rvbench::recon {

/// Estimates each SA slice's in-plane shift in `frame` against its LAX
/// contours (closed or open polylines). No LAX contour of the structure:
/// every shift 0, no warning. LAX slices parallel to the SA planes, and
/// slices whose crossings cannot fix a shift, are named in the warnings or
/// notes. `source` names the input in messages.
BreathHoldResult estimate_breath_hold_shifts(const Frame& frame, const std::string& source,
                                             const BreathHoldParams& params = {});

/// The frame with each estimated SA slice's contours moved back by its
/// shift (the LAX slices as they were).
Frame apply_breath_hold_shifts(const Frame& frame, const BreathHoldResult& shifts);

}  // namespace rvbench::recon
