#pragma once
// Settings of the graph cut (recon/cut/graph_cut.h), shared by its stages.
#include <nlohmann/json.hpp>
#include <string>

#include "recon/cut/delaunay.h"

namespace rvbench::recon {

NLOHMANN_JSON_SERIALIZE_ENUM(DelaunayBackend,
                             {{DelaunayBackend::TetGen, "tetgen"}, {DelaunayBackend::Cgal, "cgal"}})

struct GraphCutParams {
  /// Area regularisation alpha (mm) of the energy.
  double alpha_mm = 1.0;
  /// Padding of the bounding box around the point set (mm); box tets are sink.
  double box_padding_mm = 10.0;
  DelaunayBackend backend = DelaunayBackend::TetGen;
  /// Points closer than this are merged before the tetrahedralisation (mm).
  double merge_tolerance_mm = 1e-4;
  /// Between-plane constraint: a tet between two consecutive planes whose
  /// centroid lies inside (outside) the contours of both, farther than this
  /// from either contour, is source (sink) (mm).
  double between_plane_margin_mm = 0.25;
  /// Apex constraint: free tets that contain a point of the apical dome's
  /// axis (DensePointSet::apex_foot to apex, from 0.05 to
  /// apex_axis_end_fraction of its length) are source, so that the cut
  /// reaches the extrapolated apex instead of cutting a thin dome short.
  bool apex_axis_inside = true;
  /// How far along that axis, from the foot (0) to the apex (1), the apex
  /// constraint reaches; longer makes a needle that remeshing turns into a
  /// spike (recon/docs/decisions/apex-axis-end.md).
  double apex_axis_end_fraction = 0.85;
  /// Fill the tunnels of the outside region after the cut: a ventricle is a
  /// topological sphere, and the crescent's thin horns otherwise give handles.
  bool fill_tunnels = true;
  /// A tunnel fill (with the repair after it) that changes the inside volume
  /// by more than this fraction is undone: then the handle is the smaller error.
  double max_tunnel_fill_volume_fraction = 0.01;
};

/// Throws InvalidInputError for alpha_mm < 0, box_padding_mm <= 0 or
/// apex_axis_end_fraction outside (0.05, 1].
void validate(const GraphCutParams& params);
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GraphCutParams, alpha_mm, box_padding_mm, backend,
                                                merge_tolerance_mm, between_plane_margin_mm,
                                                apex_axis_inside, apex_axis_end_fraction,
                                                fill_tunnels, max_tunnel_fill_volume_fraction)

}  // namespace rvbench::recon
