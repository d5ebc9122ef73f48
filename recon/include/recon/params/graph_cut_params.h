#pragma once
// Parameters of the graph cut (section II.C of the paper): the Delaunay
// backend, the energy's alpha, the terminal constraints and the topology
// repair of the labels.
#include <nlohmann/json.hpp>
#include <string>

namespace rvbench::recon {

/// The tetrahedralisation library. TetGen's calls are serialised (it keeps
/// global state); CGAL's run concurrently.
enum class DelaunayBackend { TetGen, Cgal };
NLOHMANN_JSON_SERIALIZE_ENUM(DelaunayBackend,
                             {{DelaunayBackend::TetGen, "tetgen"}, {DelaunayBackend::Cgal, "cgal"}})
/// "tetgen" or "cgal"; throws InvalidInputError for any other name.
DelaunayBackend delaunay_backend_from_string(const std::string& name);
std::string to_string(DelaunayBackend backend);

struct GraphCutParams {
  /// Area regularisation alpha of the energy (mm).
  double alpha_mm = 1.0;
  /// Padding of the bounding box around the point set (mm); box tets are sink.
  double box_padding_mm = 10.0;
  DelaunayBackend backend = DelaunayBackend::TetGen;
  /// Points closer than this are merged before the tetrahedralisation (mm).
  double merge_tolerance_mm = 1e-4;
  /// A tet between two consecutive planes whose centroid lies inside
  /// (outside) both planes' contours, farther than this from either, is
  /// source (sink) (mm).
  double between_plane_margin_mm = 0.25;
  /// Free tets on the apical dome's axis, from 5 % to apex_axis_end_fraction
  /// of its length, are source, so the cut reaches the extrapolated apex.
  bool apex_axis_inside = true;
  /// Longer makes a needle (recon/docs/decisions/apex-axis-end.md). In (0.05, 1].
  double apex_axis_end_fraction = 0.85;
  /// Free tets whose centroid lies inside an extrapolated dome (the apex's
  /// and the branch ends', recon/src/points/point_set.h EndDome), farther
  /// than between_plane_margin_mm below it, are source: without them the
  /// area term cuts the domes flat (recon/docs/decisions/end-domes.md).
  /// The preset "paper" leaves them free.
  bool dome_inside = true;
  /// How far below a dome's surface a tet's centroid must lie to be held
  /// inside (mm): thin parts of a dome (a crescent's horns) stay free.
  double dome_margin_mm = 0.75;
  /// The same for the domes over branch ends (a contour without a partner
  /// on one side that is not the apex's).
  bool branch_dome_inside = false;
  /// Fill the outside region's tunnels after the cut: a ventricle is a
  /// topological sphere.
  bool fill_tunnels = true;
  /// A tunnel fill that changes the inside volume by more than this
  /// fraction is undone: then the handle is the smaller error.
  double max_tunnel_fill_volume_fraction = 0.01;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GraphCutParams, alpha_mm, box_padding_mm, backend,
                                                merge_tolerance_mm, between_plane_margin_mm,
                                                apex_axis_inside, apex_axis_end_fraction,
                                                dome_inside, dome_margin_mm, branch_dome_inside,
                                                fill_tunnels, max_tunnel_fill_volume_fraction)
/// Throws InvalidInputError for alpha_mm < 0, box_padding_mm <= 0,
/// apex_axis_end_fraction outside (0.05, 1] or dome_margin_mm < 0.
void validate(const GraphCutParams& params);

}  // namespace rvbench::recon
