#include "recon/reconstruct.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

#include "metrics/core/errors.h"
#include "metrics/core/json_fields.h"
#include "metrics/volume.h"
#include "recon/baselines/disc_summation.h"

namespace rvbench::recon {
using nlohmann::json;

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

PointSetParams effective_point_params(const ContourSet& set, const ReconParams& params) {
  PointSetParams p = params.points;
  // A phantom (or any writer) may say which end of the stack is the base.
  if (p.base_end == "auto") {
    auto it = set.metadata.find("base_end");
    if (it != set.metadata.end() && (it->second == "first" || it->second == "last")) p.base_end = it->second;
  }
  return p;
}
}  // namespace

json StageTimings::to_json() const {
  return {{"stack_ms", stack_ms}, {"points_ms", points_ms}, {"delaunay_ms", delaunay_ms}, {"graph_ms", graph_ms},
          {"maxflow_ms", maxflow_ms}, {"extract_ms", extract_ms}, {"smooth_ms", smooth_ms}, {"remesh_ms", remesh_ms},
          {"union_ms", union_ms}, {"validity_ms", validity_ms}, {"total_ms", total_ms}};
}

std::vector<DensePointSet> frame_point_sets(const ContourSet& set, int frame_index, const ReconParams& params) {
  const Frame& frame = set.frame(frame_index);
  const PointSetParams pp = effective_point_params(set, params);
  std::vector<DensePointSet> out;
  for (const auto& group : params.grouping.groups) {
    const ContourStack stack = build_stack(frame, group, set.source, params.stack);
    if (stack.layers.empty()) continue;
    out.push_back(build_point_set(stack, pp));
  }
  return out;
}

FrameReconstruction reconstruct_frame(const ContourSet& set, int frame_index, const ReconParams& params) {
  const auto t_start = Clock::now();
  const Frame& frame = set.frame(frame_index);
  const std::string at = "'" + set.source + "': frame " + std::to_string(frame_index);
  FrameReconstruction r;
  r.frame = frame_index;
  const PointSetParams pp = effective_point_params(set, params);
  std::vector<TriangleMesh> meshes;
  std::vector<std::optional<MeshValidity>> checked;
  std::set<std::string> seen_structures;
  for (const auto& group : params.grouping.groups) {
    auto t = Clock::now();
    const ContourStack stack = build_stack(frame, group, set.source, params.stack);
    r.timings.stack_ms += ms_since(t);
    for (const auto& w : stack.warnings)
      if (std::find(r.warnings.begin(), r.warnings.end(), w) == r.warnings.end()) r.warnings.push_back(w);
    if (stack.layers.empty()) continue;
    // A group whose structures another group already covered entirely adds nothing.
    GroupReconstruction g;
    g.name = group.name;
    g.layers = static_cast<int>(stack.layers.size());
    t = Clock::now();
    DensePointSet ps;
    try {
      ps = build_point_set(stack, pp);
    } catch (const InvalidInputError& e) {
      throw InvalidInputError(at + ": " + e.what());
    }
    r.timings.points_ms += ms_since(t);
    g.points = static_cast<int>(ps.points.size());
    g.has_apex = ps.has_apex;
    g.apex = ps.apex;
    g.cut_planes = static_cast<int>(ps.cut_planes.size());
    for (const auto& gm : ps.gaps) g.plane_cut_gaps += gm.plane_cut_interpolated;
    GraphCutResult cut;
    try {
      cut = graph_cut_surface(ps, params.cut);
    } catch (const AlgorithmError& e) {
      throw AlgorithmError(at + ", group " + group.name + ": " + e.what());
    }
    r.timings.delaunay_ms += cut.delaunay_ms;
    r.timings.graph_ms += cut.graph_ms;
    r.timings.maxflow_ms += cut.maxflow_ms;
    r.timings.extract_ms += cut.extract_ms;
    g.tetrahedra = cut.tetrahedra;
    g.repaired_tets = cut.repaired_tets;
    g.repair_filled_held = cut.repair_filled_held;
    g.dropped_inside_ml = cut.dropped_inside_ml;
    if (!cut.dropped_plane_positions_mm.empty()) {
      // A measured contour left out of the surface: never silently.
      std::string slices;
      for (double pos : cut.dropped_plane_positions_mm) {
        char at_pos[48];
        std::snprintf(at_pos, sizeof at_pos, "at %.1f mm", pos);
        std::string name = std::string("the plane ") + at_pos;
        for (const auto& layer : stack.layers)
          if (std::abs(layer.position_mm - pos) < 1e-6) name = "slice '" + layer.slice_id + "' " + at_pos;
        slices += (slices.empty() ? "" : ", ") + name;
      }
      char ml[32];
      std::snprintf(ml, sizeof ml, "%.2f", cut.dropped_inside_ml);
      r.warnings.push_back(at + ", group " + group.name + ": " + ml +
                           " mL inside the contours of " + slices +
                           " is not connected to the rest of the cut and is left out of the surface (one closed "
                           "component is kept)");
    }
    g.tunnel_tets = cut.tunnel_tets;
    g.tunnel_fill_undone = cut.tunnel_fill_undone;
    g.tunnel_growth = to_string(cut.tunnel_growth);
    g.handle_cut_tets = cut.handle_cut_tets;
    TriangleMesh mesh = std::move(cut.surface);
    g.volume_cut_ml = mesh_volume_ml(mesh);
    t = Clock::now();
    // Smoothing may fold thin wedges into self-intersections: the vertices
    // there keep their cut positions (see hc_smooth_intersection_free).
    if (params.smooth) {
      const SafeSmoothingResult sr = hc_smooth_intersection_free(mesh, params.smoothing);
      g.smoothing_iterations = sr.iterations;
      g.smoothing_frozen_vertices = sr.frozen_vertices;
    }
    r.timings.smooth_ms += ms_since(t);
    // Smoothing moves vertices only: the triangles are the cut surface's,
    // whose closedness mesh_volume_ml checked above.
    g.volume_smoothed_ml = mesh_volume_ml(mesh, /*allow_open=*/true);
    t = Clock::now();
    std::optional<MeshValidity> validity;  // of `mesh`, when already checked
    if (params.remesh.enabled) {
      SafeRemeshResult rr = isotropic_remesh_intersection_free(mesh, params.remesh);
      g.remeshed = rr.remeshed;
      g.remesh_kept_faces = rr.kept_faces;
      g.remesh_refined_kept = rr.refined_kept;
      g.remesh_unrefined_kept_faces = rr.unrefined_kept_faces;
      if (rr.remeshed) {
        mesh = std::move(rr.mesh);
        validity = rr.validity;
        if (params.low_angle.enabled) {
          LowAngleCleanupResult lc = improve_low_angle_triangles(mesh, *validity, params.low_angle);
          g.low_angle_before = lc.below_before;
          g.low_angle_after = lc.below_after;
          g.low_angle_tips_excised = lc.tips_excised;
          g.low_angle_spikes_removed = lc.spikes_removed;
          mesh = std::move(lc.mesh);
          validity = lc.validity;
        }
      }
    }
    r.timings.remesh_ms += ms_since(t);
    g.volume_ml = mesh_volume_ml(mesh);
    r.groups.push_back(g);
    meshes.push_back(std::move(mesh));
    checked.push_back(validity);
  }
  if (meshes.empty())
    throw InvalidInputError(at + ": no contours of any reconstruction group (structures: " + [&] {
      std::string s;
      for (const auto& g : params.grouping.groups)
        for (const auto& st : g.structures) s += (s.empty() ? "" : ", ") + st;
      return s;
    }() + ")");
  auto t = Clock::now();
  r.mesh = meshes.size() == 1 ? std::move(meshes[0]) : mesh_union(meshes);
  r.timings.union_ms = ms_since(t);
  t = Clock::now();
  // A single group's remeshed surface was checked by the remeshing rule.
  r.validity = checked.size() == 1 && checked[0] ? *checked[0] : check_validity(r.mesh);
  r.timings.validity_ms = ms_since(t);
  if (!r.validity.valid())
    throw AlgorithmError(at + ": the reconstructed surface is not valid (" + r.validity.summary() + ")");
  // One group: r.mesh is that group's mesh, whose volume is computed.
  r.volume_ml = meshes.size() == 1 ? r.groups.front().volume_ml : mesh_volume_ml(r.mesh);
  r.area_mm2 = mesh_area_mm2(r.mesh);
  try {
    DiscSummationParams dp;
    dp.structures = params.disc_structures;
    const auto ds = disc_summation_volume(frame, dp);
    r.disc_volume_ml = ds.volume_ml;
    r.contoured_slices = ds.contoured_slices;
  } catch (const InvalidInputError&) {
    r.disc_volume_ml = -1;
  }
  r.timings.total_ms = ms_since(t_start);
  return r;
}

// ---- parameters as JSON -------------------------------------------------------

json to_json(const ReconParams& p) {
  json groups = json::array();
  for (const auto& g : p.grouping.groups) groups.push_back({{"name", g.name}, {"structures", g.structures}});
  return {{"groups", groups},
          {"stack", {{"parallel_tolerance_deg", p.stack.parallel_tolerance_deg},
                     {"duplicate_tolerance_mm", p.stack.duplicate_tolerance_mm},
                     {"resample_spacing_mm", p.stack.resample_spacing_mm}}},
          {"points", {{"layer_spacing_mm", p.points.layer_spacing_mm}, {"interpolate", p.points.interpolate},
                      {"extrapolate", p.points.extrapolate}, {"base_end", p.points.base_end},
                      {"base_extension_fraction", p.points.base_extension_fraction},
                      {"apex_min_fraction", p.points.apex_min_fraction}, {"apex_max_fraction", p.points.apex_max_fraction},
                      {"apex_tip_fraction", p.points.apex_tip_fraction},
                      {"cap_grid_mm", p.points.cap_grid_mm},
                      {"proximity_match_fraction", p.points.proximity_match_fraction},
                      {"correspondence", p.points.correspondence}, {"normal_weight", p.points.normal_weight},
                      {"sweep_slope", p.points.sweep_slope},
                      {"cut_planes", {{"enabled", p.points.cut_planes.enabled},
                                      {"line_tolerance_mm", p.points.cut_planes.line_tolerance_mm},
                                      {"min_chord_mm", p.points.cut_planes.min_chord_mm},
                                      {"max_angle_deg", p.points.cut_planes.max_angle_deg},
                                      {"min_layers", p.points.cut_planes.min_layers},
                                      {"max_tilt_deg", p.points.cut_planes.max_tilt_deg},
                                      {"support_tolerance_mm", p.points.cut_planes.support_tolerance_mm},
                                      {"grid_mm", p.points.cut_planes.grid_mm},
                                      {"partial_planes", p.points.cut_planes.partial_planes},
                                      {"partial_max_vertex_spacing_mm", p.points.cut_planes.partial_max_vertex_spacing_mm}}}}},
          {"cut", {{"alpha_mm", p.cut.alpha_mm}, {"box_padding_mm", p.cut.box_padding_mm},
                   {"backend", to_string(p.cut.backend)}, {"merge_tolerance_mm", p.cut.merge_tolerance_mm},
                   {"between_plane_margin_mm", p.cut.between_plane_margin_mm},
                   {"apex_axis_inside", p.cut.apex_axis_inside}, {"apex_axis_end_fraction", p.cut.apex_axis_end_fraction},
                   {"fill_tunnels", p.cut.fill_tunnels},
                   {"max_tunnel_fill_volume_fraction", p.cut.max_tunnel_fill_volume_fraction}}},
          {"smooth", p.smooth},
          {"smoothing", {{"iterations", p.smoothing.iterations}, {"alpha", p.smoothing.alpha}, {"beta", p.smoothing.beta}}},
          {"remesh", {{"enabled", p.remesh.enabled}, {"target_edge_mm", p.remesh.target_edge_mm},
                      {"iterations", p.remesh.iterations}, {"relaxation_steps", p.remesh.relaxation_steps}}},
          {"low_angle", {{"enabled", p.low_angle.enabled}, {"min_angle_deg", p.low_angle.min_angle_deg},
                         {"max_normal_change_deg", p.low_angle.max_normal_change_deg},
                         {"retry_normal_change_deg", p.low_angle.retry_normal_change_deg},
                         {"retry_spike_volume_mm3", p.low_angle.retry_spike_volume_mm3},
                         {"retry_surface_offset_mm", p.low_angle.retry_surface_offset_mm},
                         {"cap_push_retry", p.low_angle.cap_push_retry},
                         {"max_surface_offset_mm", p.low_angle.max_surface_offset_mm},
                         {"max_passes", p.low_angle.max_passes}, {"spike_angle_sum_deg", p.low_angle.spike_angle_sum_deg},
                         {"max_spike_volume_mm3", p.low_angle.max_spike_volume_mm3},
                         {"max_tip_faces", p.low_angle.max_tip_faces}}},
          {"disc_structures", p.disc_structures}};
}


ReconParams recon_params_from_json(const json& j, const std::string& w) {
  ReconParams p;
  require_known_keys(j, {"groups", "stack", "points", "cut", "smooth", "smoothing", "remesh", "low_angle", "disc_structures"}, w);
  if (j.contains("groups")) {
    p.grouping.groups.clear();
    if (!j["groups"].is_array()) throw InvalidInputError(w + ": 'groups' must be an array");
    for (const auto& g : j["groups"]) {
      StructureGroup sg;
      require_known_keys(g, {"name", "structures"}, w + ".groups");
      read_field(g, "name", sg.name, w + ".groups");
      read_field(g, "structures", sg.structures, w + ".groups");
      if (sg.structures.empty()) throw InvalidInputError(w + ": group '" + sg.name + "' has no structures");
      p.grouping.groups.push_back(sg);
    }
  }
  if (j.contains("stack")) {
    const auto& s = j["stack"];
    require_known_keys(s, {"parallel_tolerance_deg", "duplicate_tolerance_mm", "resample_spacing_mm"}, w + ".stack");
    read_field(s, "parallel_tolerance_deg", p.stack.parallel_tolerance_deg, w + ".stack");
    read_field(s, "duplicate_tolerance_mm", p.stack.duplicate_tolerance_mm, w + ".stack");
    read_field(s, "resample_spacing_mm", p.stack.resample_spacing_mm, w + ".stack");
    if (!(p.stack.resample_spacing_mm > 0)) throw InvalidInputError(w + ".stack: resample_spacing_mm must be > 0");
  }
  if (j.contains("points")) {
    const auto& s = j["points"];
    const std::string ww = w + ".points";
    require_known_keys(s, {"layer_spacing_mm", "interpolate", "extrapolate", "base_end", "base_extension_fraction",
             "apex_min_fraction", "apex_max_fraction", "apex_tip_fraction", "cap_grid_mm", "proximity_match_fraction", "correspondence", "normal_weight", "sweep_slope", "cut_planes"}, ww);
    read_field(s, "layer_spacing_mm", p.points.layer_spacing_mm, ww);
    read_field(s, "interpolate", p.points.interpolate, ww);
    read_field(s, "extrapolate", p.points.extrapolate, ww);
    read_field(s, "base_end", p.points.base_end, ww);
    read_field(s, "base_extension_fraction", p.points.base_extension_fraction, ww);
    read_field(s, "apex_min_fraction", p.points.apex_min_fraction, ww);
    read_field(s, "apex_max_fraction", p.points.apex_max_fraction, ww);
    read_field(s, "apex_tip_fraction", p.points.apex_tip_fraction, ww);
    read_field(s, "cap_grid_mm", p.points.cap_grid_mm, ww);
    read_field(s, "proximity_match_fraction", p.points.proximity_match_fraction, ww);
    if (!(p.points.proximity_match_fraction >= 0)) throw InvalidInputError(ww + ": proximity_match_fraction must be >= 0");
    read_field(s, "correspondence", p.points.correspondence, ww);
    if (p.points.correspondence != "matched-normals" && p.points.correspondence != "minimal-area" &&
        p.points.correspondence != "arc-length")
      throw InvalidInputError(ww + ": correspondence must be matched-normals, minimal-area or arc-length");
    read_field(s, "normal_weight", p.points.normal_weight, ww);
    if (!(p.points.normal_weight >= 0) || !std::isfinite(p.points.normal_weight))
      throw InvalidInputError(ww + ": normal_weight must be finite and >= 0");
    read_field(s, "sweep_slope", p.points.sweep_slope, ww);
    if (!(p.points.sweep_slope >= 0) || !std::isfinite(p.points.sweep_slope))
      throw InvalidInputError(ww + ": sweep_slope must be finite and >= 0 (0: no sweep)");
    if (s.contains("cut_planes")) {
      const auto& c = s["cut_planes"];
      const std::string wc = ww + ".cut_planes";
      require_known_keys(c, {"enabled", "line_tolerance_mm", "min_chord_mm", "max_angle_deg", "min_layers", "max_tilt_deg", "support_tolerance_mm", "grid_mm",
                             "partial_planes", "partial_max_vertex_spacing_mm"}, wc);
      auto& cp = p.points.cut_planes;
      read_field(c, "enabled", cp.enabled, wc);
      read_field(c, "line_tolerance_mm", cp.line_tolerance_mm, wc);
      read_field(c, "min_chord_mm", cp.min_chord_mm, wc);
      read_field(c, "max_angle_deg", cp.max_angle_deg, wc);
      read_field(c, "min_layers", cp.min_layers, wc);
      read_field(c, "max_tilt_deg", cp.max_tilt_deg, wc);
      read_field(c, "support_tolerance_mm", cp.support_tolerance_mm, wc);
      read_field(c, "grid_mm", cp.grid_mm, wc);
      read_field(c, "partial_planes", cp.partial_planes, wc);
      read_field(c, "partial_max_vertex_spacing_mm", cp.partial_max_vertex_spacing_mm, wc);
      if (!(cp.partial_max_vertex_spacing_mm > 0) || !std::isfinite(cp.partial_max_vertex_spacing_mm))
        throw InvalidInputError(wc + ": partial_max_vertex_spacing_mm must be finite and > 0");
      if (!(cp.line_tolerance_mm > 0) || !std::isfinite(cp.line_tolerance_mm) || !(cp.min_chord_mm > 0) ||
          !std::isfinite(cp.min_chord_mm) || !(cp.grid_mm > 0) || !std::isfinite(cp.grid_mm))
        throw InvalidInputError(wc + ": line_tolerance_mm, min_chord_mm and grid_mm must be finite and > 0");
      if (!(cp.max_angle_deg >= 0 && cp.max_angle_deg < 90)) throw InvalidInputError(wc + ": max_angle_deg must lie in [0, 90)");
      if (cp.min_layers < 2) throw InvalidInputError(wc + ": min_layers must be >= 2");
      if (!(cp.max_tilt_deg > 0 && cp.max_tilt_deg < 90)) throw InvalidInputError(wc + ": max_tilt_deg must lie in (0, 90)");
      if (!(cp.support_tolerance_mm > 0) || !std::isfinite(cp.support_tolerance_mm))
        throw InvalidInputError(wc + ": support_tolerance_mm must be finite and > 0");
    }
  }
  if (j.contains("cut")) {
    const auto& s = j["cut"];
    require_known_keys(s, {"alpha_mm", "box_padding_mm", "backend", "merge_tolerance_mm", "between_plane_margin_mm", "apex_axis_inside",
                            "apex_axis_end_fraction", "fill_tunnels", "max_tunnel_fill_volume_fraction"},
                       w + ".cut");
    read_field(s, "between_plane_margin_mm", p.cut.between_plane_margin_mm, w + ".cut");
    read_field(s, "apex_axis_inside", p.cut.apex_axis_inside, w + ".cut");
    read_field(s, "apex_axis_end_fraction", p.cut.apex_axis_end_fraction, w + ".cut");
    read_field(s, "fill_tunnels", p.cut.fill_tunnels, w + ".cut");
    read_field(s, "max_tunnel_fill_volume_fraction", p.cut.max_tunnel_fill_volume_fraction, w + ".cut");
    read_field(s, "alpha_mm", p.cut.alpha_mm, w + ".cut");
    read_field(s, "box_padding_mm", p.cut.box_padding_mm, w + ".cut");
    read_field(s, "merge_tolerance_mm", p.cut.merge_tolerance_mm, w + ".cut");
    std::string backend = to_string(p.cut.backend);
    read_field(s, "backend", backend, w + ".cut");
    p.cut.backend = delaunay_backend_from_string(backend);
  }
  read_field(j, "smooth", p.smooth, w);
  if (j.contains("smoothing")) {
    const auto& s = j["smoothing"];
    require_known_keys(s, {"iterations", "alpha", "beta"}, w + ".smoothing");
    read_field(s, "iterations", p.smoothing.iterations, w + ".smoothing");
    read_field(s, "alpha", p.smoothing.alpha, w + ".smoothing");
    read_field(s, "beta", p.smoothing.beta, w + ".smoothing");
  }
  if (j.contains("remesh")) {
    const auto& s = j["remesh"];
    require_known_keys(s, {"enabled", "target_edge_mm", "iterations", "relaxation_steps"}, w + ".remesh");
    read_field(s, "enabled", p.remesh.enabled, w + ".remesh");
    read_field(s, "target_edge_mm", p.remesh.target_edge_mm, w + ".remesh");
    read_field(s, "iterations", p.remesh.iterations, w + ".remesh");
    read_field(s, "relaxation_steps", p.remesh.relaxation_steps, w + ".remesh");
  }
  if (j.contains("low_angle")) {
    const auto& s = j["low_angle"];
    const std::string wl = w + ".low_angle";
    require_known_keys(s, {"enabled", "min_angle_deg", "max_normal_change_deg", "max_surface_offset_mm", "max_passes",
                           "spike_angle_sum_deg", "max_spike_volume_mm3", "max_tip_faces", "retry_normal_change_deg",
                           "retry_spike_volume_mm3", "retry_surface_offset_mm", "cap_push_retry"}, wl);
    read_field(s, "enabled", p.low_angle.enabled, wl);
    read_field(s, "min_angle_deg", p.low_angle.min_angle_deg, wl);
    read_field(s, "max_normal_change_deg", p.low_angle.max_normal_change_deg, wl);
    read_field(s, "retry_normal_change_deg", p.low_angle.retry_normal_change_deg, wl);
    read_field(s, "retry_spike_volume_mm3", p.low_angle.retry_spike_volume_mm3, wl);
    read_field(s, "retry_surface_offset_mm", p.low_angle.retry_surface_offset_mm, wl);
    read_field(s, "cap_push_retry", p.low_angle.cap_push_retry, wl);
    read_field(s, "max_surface_offset_mm", p.low_angle.max_surface_offset_mm, wl);
    read_field(s, "max_passes", p.low_angle.max_passes, wl);
    read_field(s, "spike_angle_sum_deg", p.low_angle.spike_angle_sum_deg, wl);
    read_field(s, "max_spike_volume_mm3", p.low_angle.max_spike_volume_mm3, wl);
    read_field(s, "max_tip_faces", p.low_angle.max_tip_faces, wl);
  }
  read_field(j, "disc_structures", p.disc_structures, w);
  return p;
}

}  // namespace rvbench::recon
