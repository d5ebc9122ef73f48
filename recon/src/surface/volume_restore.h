#pragma once
// Volume restoration of the final surface (VolumeRestoreParams): the smooth
// surface's volume from the faceted one, and a normal offset that reaches it.
#include "recon/diagnostics.h"
#include "recon/params/surface_params.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::recon {

/// Volume (mm^3) between a closed, outward-oriented mesh and the surface of
/// its curved point-normal triangles (Vlachos et al. 2001: a cubic patch per
/// face from its corners and their area-weighted vertex normals), positive
/// where the patches bulge outward: what a faceted surface whose vertices lie
/// on a smooth one is missing. Each patch's displacement is integrated over
/// its face exactly (the mean of a cubic Bernstein basis function over a
/// triangle is 1/10) along the face normal.
double facet_deficit_mm3(const TriangleMesh& mesh);

/// Per vertex of `smoothed` (the cut surface `cut` after smoothing: same
/// triangles), the normal offset that undoes smoothing's drift along the
/// normal and adds the vertex's share of the facet deficit (each face's
/// facet deficit over its area, shared by its corners), averaged
/// `passes` times over each vertex's neighbours so that the cut's
/// point-to-point noise is not restored with it. Positive outward (mm).
std::vector<double> local_restore_offsets(const TriangleMesh& cut, const TriangleMesh& smoothed,
                                          int passes);

/// Moves every vertex of `mesh` along its area-weighted normal by its offset.
void offset_vertices(TriangleMesh& mesh, const std::vector<double>& offsets);

/// Moves every vertex of `mesh` (closed, outward-oriented) along its
/// area-weighted normal by one common offset until the enclosed volume is
/// target_mm3: offset += (target - volume) / area, up to max_iterations
/// times or until the volumes agree to 1e-9 relative. Returns the offset
/// (mm, positive outward) and the iterations run. Checks nothing: the caller
/// checks the result's validity.
std::pair<double, int> offset_to_volume(TriangleMesh& mesh, double target_mm3, int max_iterations);

}  // namespace rvbench::recon
