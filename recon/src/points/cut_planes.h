#pragma once
// Planar cuts across a contour stack (a valve plane, the end of an outflow
// tract): their detection from straight chords of the measured contours, and
// interpolation across them as the wall clipped by the plane's line at each
// level (recon/docs/method.md, "Planar cuts").
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "points/correspondence.h"
#include "rvbench/polygon.h"
#include "stack/stack.h"

namespace rvbench::recon {

/// A straight run of a measured contour.
struct Chord {
  int layer = 0;    ///< Index into ContourStack::layers.
  int contour = 0;  ///< Index into that layer's contours (and measured).
  Eigen::Vector2d a{0, 0},
      b{0, 0};  ///< Ends in the stack's (u, v) frame, CCW order (region on the left).
  std::vector<Eigen::Vector2d> points;  ///< Every vertex of the run.
  /// The contour does not lie wholly behind the run, only its ends turn
  /// into the region (partial_straight_runs).
  bool partial = false;
};

/// A plane cutting the stack: the shape lies where normal . x <= offset
/// (patient space, mm; unit normal).
struct CutPlane {
  Eigen::Vector3d normal{0, 0, 1};
  double offset = 0;
  std::vector<Chord> chords;
  double max_residual_mm = 0;  ///< Largest distance of a chord vertex from the plane.
  /// Some chord is partial: the plane bounds one structure of a union (the
  /// body under its valve plane), and others may reach beyond it (an outflow
  /// tract that rises through it).
  bool partial = false;
};

/// The straight runs of one CCW polygon that the whole polygon lies on the
/// left of, longest first, disjoint: (first, last) vertex indices, at least
/// three vertices each (a single edge is no evidence of a straight cut: every
/// edge of a sparse convex contour would pass). Throws InvalidInputError for a
/// polygon of fewer than 3 vertices or a tolerance or length that is not
/// finite and > 0.
std::vector<std::pair<int, int>> straight_runs(const Polygon2& polygon, double tolerance_mm,
                                               double min_length_mm);

/// The straight runs (as straight_runs) that the whole polygon does not lie
/// behind but with an end that turns into the region: the vertex before the
/// first or after the last lies on the left of the run's line, beyond the
/// tolerance. Where a second structure joined to the cut one crosses the
/// plane, the first's chord ends so where its wall meets the plane while
/// the second rises beyond the line; a notch's floor, whose ends both turn
/// the other way, is no chord. Same contract as straight_runs.
std::vector<std::pair<int, int>> partial_straight_runs(const Polygon2& polygon, double tolerance_mm,
                                                       double min_length_mm);

/// Planes cutting the stack, from the chords of its measured contours
/// (layers' `measured`, or `contours` where none). Empty when disabled or
/// none is found. Throws InvalidInputError for parameters out of range.
std::vector<CutPlane> detect_cut_planes(const ContourStack& stack,
                                        const CutPlaneParams& params = {});

/// A half-plane m . w <= c in a layer's (u, v) frame (unit m).
struct HalfPlane2 {
  Eigen::Vector2d m{1, 0};
  double c = 0;
};

/// How far the polygon reaches beyond the half-plane's line: the largest
/// m . w - c over its vertices (> 0: some vertex lies outside; about 0: it
/// touches the line; -infinity for an empty polygon).
double reach_beyond(const Polygon2& polygon, const HalfPlane2& half_plane);

/// The part of a CCW simple polygon inside the half-plane: CCW polygons,
/// several where the line crosses it more than twice, none where it lies
/// outside. Exact along the line (its crossings with the edges). Returns
/// an empty vector where the crossings do not pair up (a self-intersecting
/// polygon). Throws InvalidInputError for fewer than 3 vertices.
std::vector<Polygon2> clip_to_half_plane(const Polygon2& polygon, const HalfPlane2& half_plane);

/// The plane's half-plane on the layer at `position_mm` of `stack`.
/// Precondition: the plane is not parallel to the layers.
HalfPlane2 half_plane_on_layer(const CutPlane& plane, const ContourStack& stack,
                               double position_mm);

/// One side of a gap that a plane cuts.
struct CutSide {
  Polygon2 contour;       ///< CCW, in the layer's (u, v) frame.
  HalfPlane2 half_plane;  ///< The plane's half-plane on this layer.
  /// The contour's partner on the next layer away from the other side, and
  /// that layer's distance (mm, > 0); empty where there is none.
  Polygon2 beyond;
  double beyond_mm = 0;
  /// The plane cuts `beyond` too: its signed distance still extrapolates the
  /// wall, but its points give no tangent.
  bool beyond_is_cut = false;
  /// The plane's half-plane on `beyond`'s layer (used where a contour
  /// reaches beyond its line: a partial plane).
  HalfPlane2 beyond_half_plane;
};

/// Sections at fractions `ts` (each in (0, 1)) between sides a (fraction 0)
/// and b (fraction 1) of a gap of gap_mm that one plane cuts (the line at
/// fraction t moves linearly between the two half-planes). The rule:
///  1. the walls: each side gets the part the cut removed from it, where the
///     other side has it: W_a = a u (V_a \ h_a), where V_a is the other
///     side's region extrapolated to a's layer by signed distance through
///     the other side and its `beyond` partner (sd_b + (sd_b - sd_beyond)
///     gap / beyond_mm; without a partner, b itself);
///  2. W_t along the point correspondence of W_a and W_b: cubic Hermite,
///     tangents from the `beyond` partners the plane does not cut (the
///     chord otherwise), linear where the cubic self-intersects;
///  3. the section: W_t clipped by the half-plane at t (exactly, along the
///     line).
/// Where a side reaches beyond its own line (a partial plane: a second
/// structure crosses the plane, as an outflow tract rises through the valve
/// plane of the body), each side is split by its line into the part inside,
/// I, and the part beyond, O, and the rule applies to each on its side of
/// the line: W as in 1., the whole side united with the other side's I
/// (extrapolated through its partner's I) in the strip beyond this side's
/// line (the whole side, so that the part of the second structure that the
/// moving line brings inside is there), B from the O parts alone with the
/// half-planes reversed (the structure beyond the
/// line, where this side's line hides it in the cut one, is the other
/// side's O, extrapolated); at fraction t the walls are blended by signed
/// distance, and the section is (W_t inside the line at t) union (B_t
/// beyond it), the zero level of min(max(W_t, l_t), max(B_t, -l_t - g))
/// (l_t the line's signed distance, g the grid spacing: B_t reaches a cell
/// into the inside, so that no seam stays along the line where both are,
/// and the line stays exact where only W_t is).
/// Signed distances on a grid of params.grid_mm; the sections resampled to
/// `spacing_mm`. Returns one set of CCW polygons per fraction, or an empty
/// vector where the rule does not apply (a side reaches beyond its own line
/// and params.partial_planes is off,
/// W_a or W_b is not one region, an interpolated wall self-intersects, a
/// section is empty): the caller
/// interpolates otherwise. Throws InvalidInputError for a fraction outside
/// (0, 1), a polygon of fewer than 3 vertices (an empty `beyond` aside), a
/// non-positive beyond_mm with a partner, or a spacing, grid or gap that
/// is not finite and > 0.
std::vector<std::vector<Polygon2>> plane_cut_interpolate(
    const CutSide& a, const CutSide& b, const std::vector<double>& ts, double gap_mm,
    double spacing_mm, const CutPlaneParams& params = {},
    const CorrespondenceParams& correspondence = {});

}  // namespace rvbench::recon
