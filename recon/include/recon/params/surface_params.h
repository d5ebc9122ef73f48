#pragma once
// Parameters of the surface stage (section II.D of the paper): HC
// smoothing, isotropic remeshing and the low-angle clean-up after it.
#include <nlohmann/json.hpp>
#include <vector>

namespace rvbench::recon {

/// Improved Laplacian ("HC") smoothing (Vollmer, Mencl and Mueller 1999).
struct HcSmoothingParams {
  bool enabled = true;
  int iterations = 10;
  /// Pull toward the original points (0 = none), in [0, 1].
  double alpha = 0.0;
  /// Weight of a vertex's own correction against its neighbours', in [0, 1].
  double beta = 0.5;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(HcSmoothingParams, enabled, iterations, alpha, beta)
/// Throws InvalidInputError naming the field for iterations < 0 or alpha or
/// beta outside [0, 1].
void validate(const HcSmoothingParams& params);

/// Isotropic remeshing toward a target edge length (Botsch and Kobbelt
/// 2004; CGAL's isotropic_remeshing). Vertices are not projected back onto
/// the input (recon/docs/decisions/remeshing-passes.md).
struct RemeshParams {
  bool enabled = true;
  double target_edge_mm = 2.0;
  /// Split/collapse/flip/relax passes (recon/docs/decisions/remeshing-passes.md).
  int iterations = 3;
  /// Tangential relaxation steps per pass (CGAL's default 1); more push
  /// vertices through thin wedges.
  int relaxation_steps = 1;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RemeshParams, enabled, target_edge_mm, iterations,
                                                relaxation_steps)
/// Throws InvalidInputError naming the field for target_edge_mm not finite
/// and > 0, iterations < 1 or relaxation_steps < 0.
void validate(const RemeshParams& params);

/// Volume restoration after smoothing and remeshing (recon/docs/
/// decisions/volume-restoration.md). The cut surface's vertices are the
/// points, which lie on the true surface, and its faces are chords between
/// them: a faceted surface inscribed in a smooth one holds less volume, and
/// smoothing and remeshing shrink it further. The smooth surface's volume is
/// estimated as the cut's plus the volume between each face of the smoothed
/// mesh and its curved point-normal (PN) patch; the final surface is then
/// offset along its vertex normals until it encloses that volume. An offset
/// surface that is not valid is dropped (the unrestored one is kept).
/// Off by default (the preset "volume-restore" turns it on): it removes
/// most of the volume bias and brings exact phantoms' mean distance closer,
/// but moves the Hausdorff distance and noisy contours' surfaces the wrong
/// way on some configurations (the decision record's numbers).
struct VolumeRestoreParams {
  bool enabled = false;
  /// Add the facets' deficit to the cut's volume; false: restore the cut's
  /// volume only (undo what smoothing and remeshing took).
  bool facet_deficit = true;
  /// Before remeshing, each vertex of the smoothed surface is moved along its
  /// normal by smoothing's drift there plus its share of the facet deficit
  /// (averaged over local_passes rings of neighbours), so that convex and
  /// concave parts move each their own way; the offset after remeshing is
  /// then only what is left. False: one common offset after remeshing.
  bool local = true;
  int local_passes = 3;
  /// Offset iterations (each one exact to first order in the offset).
  int max_iterations = 4;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(VolumeRestoreParams, enabled, facet_deficit, local,
                                                local_passes, max_iterations)
/// Throws InvalidInputError naming the field for max_iterations < 1.
void validate(const VolumeRestoreParams& params);

/// Local edits (flips, collapses, valence-3 removals, moves, spike and tip
/// removal) that raise the smallest angle of the triangles remeshing leaves
/// below min_angle_deg, each kept only where it improves and keeps the
/// surface in place (recon/docs/method.md, "Low-angle clean-up").
struct LowAngleCleanupParams {
  bool enabled = true;
  /// Triangles with a smallest angle below this are worked on (deg), in (0, 60).
  double min_angle_deg = 10;
  /// No face an edit leaves may turn its normal by more than this (deg), in (0, 90].
  double max_normal_change_deg = 25;
  /// Retries where low-angle triangles are left, each widening one limit
  /// further (the widenings add up; recon/docs/decisions/low-angle-retries.md):
  /// first the normal limit to each of these in turn (deg, at most 90)...
  std::vector<double> retry_normal_change_deg = {45, 60};
  /// ...then spikes and tips up to this volume (mm^3)...
  double retry_spike_volume_mm3 = 3;
  /// ...then edits that move the surface up to this (mm)...
  double retry_surface_offset_mm = 0.5;
  /// ...and last a run that pushes open the caps no other edit improves.
  bool cap_push_retry = true;
  /// No edit moves the surface by more than this (mm).
  double max_surface_offset_mm = 0.25;
  /// Sweeps over the remaining low-angle triangles.
  int max_passes = 6;
  /// A valence-3 vertex whose corner angles sum to less than this is a
  /// spike tip, removed when it cuts off at most max_spike_volume_mm3 (deg; 0: off).
  double spike_angle_sum_deg = 120;
  /// Largest volume a spike removal or tip excision may cut off (mm^3).
  double max_spike_volume_mm3 = 1.0;
  /// Tips (the surface behind a 3-cycle of edges that is not a face) of at
  /// most this many faces become one face (below 3: off).
  int max_tip_faces = 64;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LowAngleCleanupParams, enabled, min_angle_deg,
                                                max_normal_change_deg, retry_normal_change_deg,
                                                retry_spike_volume_mm3, retry_surface_offset_mm,
                                                cap_push_retry, max_surface_offset_mm, max_passes,
                                                spike_angle_sum_deg, max_spike_volume_mm3,
                                                max_tip_faces)
/// Throws InvalidInputError naming the field for a value outside its range
/// (angles as above, volumes and offsets >= 0, counts >= 0).
void validate(const LowAngleCleanupParams& params);

}  // namespace rvbench::recon
