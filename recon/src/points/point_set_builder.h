#pragma once
// The steps of build_point_set (points/point_set.h) as one class over the
// stack, the matching of neighbouring layers and the output, its members
// defined by subject: point_set.cpp (output, measured layers, the run),
// point_set_matching.cpp (matching, planar cuts), point_set_interpolation.cpp
// and point_set_ends.cpp (base cap, branch ends, apex).
#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "points/correspondence.h"
#include "points/cut_planes.h"
#include "points/medial_axis.h"
#include "points/point_set.h"
#include "rvbench/polygon.h"

namespace rvbench::recon {

inline void bounds_of(const std::vector<Polygon2>& polys, Eigen::Vector2d& lo,
                      Eigen::Vector2d& hi) {
  for (const auto& p : polys)
    for (const auto& q : p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
}

inline std::vector<double> fractions(int n_int) {
  std::vector<double> ts;
  for (int t = 1; t <= n_int; ++t) ts.push_back(static_cast<double>(t) / (n_int + 1));
  return ts;
}

// Endpoints and tangents of the cubic Hermite curves between two matched
// contours, one per correspondence node (the last node closes the turn).
struct HermiteEnds {
  std::vector<Eigen::Vector2d> P0, P1, M0, M1;
};

// The steps of build_point_set, sharing the stack, the matching of
// neighbouring layers and the output.
class PointSetBuilder {
 public:
  PointSetBuilder(const ContourStack& stack, const PointSetParams& params)
      : stack_(stack), params_(params), layers_(stack.layers), K_(stack.layers.size()) {
    corr_params_.method = params.correspondence;
    corr_params_.normal_weight = params.normal_weight;
    out_.group = stack.group;
    out_.origin = stack.origin;
    out_.u = stack.u;
    out_.v = stack.v;
    out_.normal = stack.normal;
    // In-plane spacing from the resampled contours.
    double len = 0;
    std::size_t count = 0;
    for (const auto& l : layers_)
      for (const auto& c : l.contours) {
        len += perimeter(c);
        count += c.size();
      }
    spacing_ = len / static_cast<double>(count);
    std::vector<double> gaps;
    for (std::size_t k = 1; k < K_; ++k)
      gaps.push_back(layers_[k].position_mm - layers_[k - 1].position_mm);
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    out_.slice_spacing_mm = gaps[gaps.size() / 2];
    layer_spacing_ = params.layer_spacing_mm > 0 ? params.layer_spacing_mm : spacing_;
    out_.base_is_first = base_is_first();
  }

  DensePointSet run();

 private:
  // ---- output ---------------------------------------------------------------

  void add_point(const Eigen::Vector2d& w, double s, PointKind kind, int plane);
  int add_plane(double s, std::vector<Polygon2> contours, bool measured);
  void add_contour_points(const Polygon2& p, double s, PointKind kind, int plane);

  // With PointSetParams::long_axis_ends, the stack beyond layer k in
  // direction dir from the long-axis contours (recon/src/points/long_axis_extension.h):
  // each level a synthetic constraint plane with its contour points, the
  // last one's inside covered by a grid of points like the base cap.
  // Returns false (nothing added) where the rule does not apply.
  bool add_long_axis_extension(std::size_t k, int dir,
                               double max_height_mm = std::numeric_limits<double>::infinity());

  // A cap's inner points: a grid over contour c at position s (spacing
  // PointSetParams::cap_grid_mm, else the resampling spacing), keeping the
  // nodes inside it farther than 0.3 grid steps from its boundary (the
  // contour's own points cover the rim).
  void add_cap_grid(const Polygon2& c, double s, int plane);

  // The long-axis sections' points, after every short-axis one (of two
  // points that the cut domain merges, the earlier is kept).
  void add_long_axis();

  // ---- base end and measured layers -----------------------------------------

  bool base_is_first() const;

  // Measured layers keep the drawn vertices (exactly on the contour);
  // resampled copies drive matching and interpolation.
  void add_measured_layers();

  // ---- matching ----------------------------------------------------------------

  double gap_of(std::size_t k) const { return layers_[k + 1].position_mm - layers_[k].position_mm; }

  // Per gap: the overlap graph's components (one-to-one pairs and branchings),
  // then proximity pairs among the contours that overlap nothing.
  void match_layers();

  void pair(std::size_t k, std::size_t i, int j);

  GapMatch match_gap(std::size_t k);

  // ---- planar cuts -----------------------------------------------------------

  // The plane holding a chord of each measured contour, or -1. Valve planes
  // and the outflow tract's end are at the base: a plane held by chords in
  // the apical half (straight joins of small apical contours) is not used.
  // Every contour that reaches a plane's line is cut by it, whether or not
  // its chord there is long enough to have found the plane; one that lies
  // wholly beyond a partial plane's line (the second structure, above the
  // first's valve plane) is not, and a partial plane cuts only the contours
  // with a chord on it. Where several planes cut a contour, the one with a
  // chord on it comes first.
  void assign_cut_planes();

  // ---- interpolation -------------------------------------------------------------

  // The intermediate layers of gap k: every one-to-one pair, then every
  // branching, then one constraint plane per level that holds a contour.
  void interpolate_gap(std::size_t k);

  using Levels = std::vector<std::vector<Polygon2>>;  // per intermediate level, its contours

  // Shape-based interpolation: the zero level of the blended signed
  // distances of the two sides (Herman et al. 1992). For regions that do
  // not overlap (proximity pairs), each side is first moved by its share of
  // the offset between the area centroids, so the blend slides from one to
  // the other instead of vanishing between them.
  void shape_based(const std::vector<Polygon2>& pa, const std::vector<Polygon2>& pb, bool slide,
                   int n_int, Levels& inter) const;

  // A neighbour's point on a plane's cut follows the cut, not the wall: a
  // tangent through it would too, and the chord between the two contours
  // serves instead.
  std::function<bool(const Eigen::Vector2d&)> on_cut(std::size_t layer, std::size_t c) const;

  // Cubic Hermite through corresponding points of up to four layers: the
  // tangents come from the neighbours beyond the gap where they are matched.
  HermiteEnds hermite_ends(std::size_t k, std::size_t i, std::size_t j) const;

  // One one-to-one pair, by the first rule that gives every level: across a
  // planar cut, by the sweep, along the correspondence, else by shape.
  void interpolate_pair(std::size_t k, std::size_t i, std::size_t j, int n_int, Levels& inter);

  // Across a planar cut: the wall clipped by the plane's line at each level.
  // Where the two sides are cut by different planes, the one whose line
  // moves farther across the gap (the shallower) is followed.
  bool interpolate_across_cut(std::size_t k, std::size_t i, std::size_t j, int n_int,
                              Levels& inter);

  // The sweep, where a surface is inclined more than atan(sweep_slope) from
  // the long axis between the two slices (a valve plane crossing them): the
  // correspondence moves some point farther than that.
  bool sweep(std::size_t k, std::size_t i, std::size_t j, const HermiteEnds& e, int n_int,
             Levels& inter);

  // ---- extrapolation ---------------------------------------------------------------

  std::size_t base_layer() const { return out_.base_is_first ? 0 : K_ - 1; }
  int base_dir() const;

  // The base: a flat cap base_extension_fraction of a slice spacing beyond
  // its slice. With base_cap_plane the cap level is a constraint plane
  // holding the basal contours, so the slab between the basal slice and the
  // cap is constrained like the slab between two slices; left free, the
  // area term cuts its rim.
  void add_base_cap();

  // A contour has a one-to-one or branching partner on side `dir`.
  bool partnered(std::size_t k, std::size_t i, int dir) const;

  // Branch ends: every contour without a partner on one side, other than
  // the base layer's side toward the base, gets a dome over its medial axis;
  // the apical end's dome is the apex.
  void add_branch_ends_and_apex();

  // Apex height from the shrinking areas of the chain toward the apex: the
  // distance beyond the apical slice where the area reaches zero, quadratic
  // through three layers when it has a root in range, else linear; half a
  // slice spacing when the areas do not shrink.
  double apex_height(std::size_t k, std::size_t i, int dir) const;

  // The apex lies over the point where the medial axis' thin ends converge
  // (medial_tip_centre): the gap between a crescent's horns. The pole, the
  // thickest point, sits in the middle of a crescent's arc. A round
  // contour's thin ends are boundary noise, so its apex stays over the
  // pole: the weight of the tip centre grows from 0 at elongation 2 to 1 at
  // 4 (noisy circles reach about 2.2, apical crescents 7.5 and more).
  void add_apex(std::size_t k, std::size_t i, int dir, const std::vector<MedialPoint>& axis,
                const MedialPoint& pole);

  // Dome over `contour` (at position s0) toward direction dir (+1/-1), height
  // d. Height over w: d * (delta/delta_max) * (2 - delta/delta_max), delta
  // the distance to the boundary (its ridge is the medial axis): a
  // paraboloid over the medial axis, exact for a paraboloidal apex. Every
  // point also shifts by `lean` times its share of the height, so the dome
  // leans and its top stands `lean` away (the apex's offset from the pole).
  void add_dome(const Polygon2& contour, double s0, int dir, double d,
                const Eigen::Vector2d& lean = Eigen::Vector2d::Zero());

  void check_finite() const;

  const ContourStack& stack_;
  const PointSetParams& params_;
  const std::vector<StackLayer>& layers_;
  const std::size_t K_;
  CorrespondenceParams corr_params_;
  DensePointSet out_;
  double spacing_ = 1.5;  // in-plane resampling spacing
  double layer_spacing_ = 1.5;
  // Matching: up_[k][i] the one-to-one partner in layer k + 1 of contour i
  // of layer k (-1: none), down_ the reverse; the correspondence of each
  // pair by its lower contour; proximity pairs' lower contours, and
  // branchings (contours of layer k, of layer k + 1), per gap.
  std::vector<std::vector<int>> up_, down_;
  std::vector<std::vector<ContourCorrespondence>> corr_up_;
  std::vector<std::vector<int>> proximity_;
  std::vector<std::vector<std::pair<std::vector<int>, std::vector<int>>>> branch_groups_;
  std::vector<std::vector<int>> cut_plane_of_;  // per layer and contour: the planar cut, -1 none
};

}  // namespace rvbench::recon
