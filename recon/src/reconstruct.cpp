#include "recon/reconstruct.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "cut/graph_cut.h"
#include "frame_stages.h"
#include "metrics/volume.h"
#include "points/point_set.h"
#include "recon/baselines/disc_summation.h"
#include "rvbench/errors.h"
#include "rvbench/json_fields.h"
#include "stack/breath_hold.h"
#include "stack/stack.h"
#include "surface/low_angle_cleanup.h"
#include "surface/remeshing.h"
#include "surface/smoothing.h"
#include "surface/volume_restore.h"

namespace rvbench::recon {
using nlohmann::json;

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

PointSetParams effective_point_params(const ContourSet& set, const ReconParams& params) {
  PointSetParams p = params.points;
  // A phantom (or any writer) may say which end of the stack is the base.
  if (p.base_end == BaseEnd::Auto) {
    auto it = set.metadata.find("base_end");
    if (it != set.metadata.end() && (it->second == "first" || it->second == "last"))
      p.base_end = enum_from_string<BaseEnd>(it->second, "base_end");
  }
  return p;
}

// A measured contour left out of the surface: never silently.
std::string dropped_contour_warning(const std::string& at, const ContourStack& stack,
                                    const GraphCutResult& cut) {
  std::string slices;
  for (double pos : cut.dropped_plane_positions_mm) {
    char at_pos[48];
    std::snprintf(at_pos, sizeof at_pos, "at %.1f mm", pos);
    std::string name = std::string("the plane ") + at_pos;
    for (const auto& layer : stack.layers)
      if (std::abs(layer.position_mm - pos) < 1e-6)
        name = "slice '" + layer.slice_id + "' " + at_pos;
    slices += (slices.empty() ? "" : ", ") + name;
  }
  char ml[32];
  std::snprintf(ml, sizeof ml, "%.2f", cut.stats.repair.dropped_inside_ml);
  return at + ", group " + group_label(stack) + ": " + ml + " mL inside the contours of " + slices +
         " is not connected to the rest of the cut and is left out of the surface (one closed "
         "component is kept)";
}

void record_cut(const GraphCutResult& cut, GroupReconstruction& g, StageTimings& timings) {
  timings.delaunay_ms += cut.delaunay_ms;
  timings.graph_ms += cut.graph_ms;
  timings.maxflow_ms += cut.maxflow_ms;
  timings.extract_ms += cut.extract_ms;
  g.cut = cut.stats;
}

// The final surface offset to the cut's volume plus the facets' deficit
// (VolumeRestoreParams); kept only when valid.
void restore_volume(TriangleMesh& mesh, std::optional<MeshValidity>& validity, double deficit_mm3,
                    const VolumeRestoreParams& p, GroupReconstruction& g) {
  VolumeRestoreStats& st = g.volume_restore;
  st.deficit_ml = deficit_mm3 / 1000;
  st.target_ml = g.volume_cut_ml + st.deficit_ml;
  TriangleMesh moved = mesh;
  const auto [offset, iterations] = offset_to_volume(moved, 1000 * st.target_ml, p.max_iterations);
  st.offset_mm = offset;
  st.iterations = iterations;
  MeshValidity v = check_validity(moved);
  if (!v.valid()) return;
  mesh = std::move(moved);
  validity = v;
  st.restored = true;
}

// Step 7 of the method on one group's cut surface: HC smoothing, isotropic
// remeshing and the low-angle clean-up, then the volume restoration.
// Returns the validity of the result when remeshing or the restoration
// checked it.
std::optional<MeshValidity> smooth_and_remesh(TriangleMesh& mesh, const ReconParams& params,
                                              GroupReconstruction& g, StageTimings& timings) {
  auto t = Clock::now();
  const VolumeRestoreParams& vr = params.volume_restore;
  const TriangleMesh cut = vr.enabled && vr.local ? mesh : TriangleMesh{};
  // Smoothing may fold thin wedges into self-intersections: the vertices
  // there keep their cut positions (see hc_smooth_intersection_free).
  if (params.smoothing.enabled) {
    g.smoothing = hc_smooth_intersection_free(mesh, params.smoothing);
  }
  timings.smooth_ms += ms_since(t);
  // Smoothing moves vertices only: the triangles are the cut surface's,
  // whose closedness mesh_volume_ml checked before.
  g.volume_smoothed_ml = mesh_volume_ml(mesh, /*allow_open=*/true);
  t = Clock::now();
  const double deficit = vr.enabled && vr.facet_deficit ? facet_deficit_mm3(mesh) : 0.0;
  if (vr.enabled && vr.local) {
    TriangleMesh moved = mesh;
    offset_vertices(moved, local_restore_offsets(cut, mesh, vr.local_passes));
    if (self_intersecting_face_pairs(moved).empty()) mesh = std::move(moved);
  }
  timings.restore_ms += ms_since(t);
  t = Clock::now();
  std::optional<MeshValidity> validity;
  if (params.remesh.enabled) {
    SafeRemeshResult rr = isotropic_remesh_intersection_free(mesh, params.remesh);
    g.remesh = rr.stats;
    if (rr.stats.remeshed) {
      mesh = std::move(rr.mesh);
      validity = rr.validity;
      if (params.low_angle.enabled) {
        LowAngleCleanupResult lc = improve_low_angle_triangles(mesh, *validity, params.low_angle);
        g.low_angle = lc.stats;
        mesh = std::move(lc.mesh);
        validity = lc.validity;
      }
    }
  }
  timings.remesh_ms += ms_since(t);
  t = Clock::now();
  if (vr.enabled) restore_volume(mesh, validity, deficit, vr, g);
  timings.restore_ms += ms_since(t);
  return validity;
}

struct GroupSurface {
  GroupReconstruction record;
  TriangleMesh mesh;
  std::optional<MeshValidity> validity;  // of `mesh`, when already checked
};

// Steps 4-7 of the method on one group's stack.
GroupSurface reconstruct_group(const ContourStack& stack, const PointSetParams& point_params,
                               const ReconParams& params, const std::string& at,
                               FrameReconstruction& r) {
  GroupSurface s;
  GroupReconstruction& g = s.record;
  g.name = stack.group;

  // 4-5. Matching, interpolation and apical extrapolation: the dense point set.
  // 6. Delaunay, terminals, capacities, max-flow, the labels made a clean
  // ball, the surface between inside and outside.
  DensePointSet points;
  GraphCutResult cut;
  auto points_and_cut = [&](const PointSetParams& pp) {
    auto t = Clock::now();
    try {
      points = build_point_set(stack, pp);
    } catch (const InvalidInputError& e) {
      throw InvalidInputError(at + ": " + e.what());
    }
    r.timings.points_ms += ms_since(t);
    try {
      cut = graph_cut_surface(points, params.cut);
    } catch (const AlgorithmError& e) {
      throw AlgorithmError(at + ", group " + group_label(stack) + ": " + e.what());
    }
  };
  points_and_cut(point_params);
  // The stack extended by long-axis contours can leave handles that the
  // tunnel fill cannot close within its volume bound (misregistered
  // long-axis contours): then the ends come from the conventions instead.
  if (cut.stats.repair.tunnel_fill_undone &&
      (points.base_from_long_axis || points.apex_from_long_axis)) {
    PointSetParams conventional = point_params;
    conventional.long_axis_ends = false;
    points_and_cut(conventional);
    r.warnings.push_back(at + ", group " + group_label(stack) +
                         ": the stack extended by the long-axis contours gave a surface with "
                         "handles; its ends were reconstructed with the cap and dome "
                         "conventions instead");
  }
  g.points = point_set_stats(stack, points);
  if (points.base_landmarks_inside_mm > 0) {
    char mm[32];
    std::snprintf(mm, sizeof mm, "%.1f", points.base_landmarks_inside_mm);
    r.warnings.push_back(at + ", group " + group_label(stack) +
                         ": every valve point lies inside the basal slice (the farthest " + mm +
                         " mm inside): the short-axis contours reach past the valve; the valve "
                         "points are not used to bound the base");
  }
  for (const auto& [slice, a] : points.long_axis_end_disagreements) {
    char what[160];
    if (a.unmatched > 0)
      std::snprintf(what, sizeof what,
                    "at %d of the %d places where the long-axis planes cross its contours no "
                    "long-axis contour reaches its plane",
                    a.unmatched, a.ends);
    else
      std::snprintf(what, sizeof what,
                    "the long-axis contours cross its plane %.1f mm (RMS) from its contours "
                    "(more than 2 mm)",
                    a.rms_mm);
    r.warnings.push_back(at + ", slice '" + slice + "': " + what +
                         ": the stack is not extended beyond it by them; the end convention (cap "
                         "or dome) is used");
  }

  record_cut(cut, g, r.timings);
  // Below 0.005 mL (0.00 as printed) the part left out is a sliver of the
  // tets at a contour: recorded in the summary (cut.repair.dropped_inside_ml),
  // not worth a warning.
  if (!cut.dropped_plane_positions_mm.empty() && cut.stats.repair.dropped_inside_ml >= 0.005)
    r.warnings.push_back(dropped_contour_warning(at, stack, cut));
  s.mesh = std::move(cut.surface);
  g.volume_cut_ml = mesh_volume_ml(s.mesh);

  // 7. Smoothing, remeshing, low-angle clean-up.
  s.validity = smooth_and_remesh(s.mesh, params, g, r.timings);
  g.volume_ml = mesh_volume_ml(s.mesh);
  return s;
}

std::string structures_of(const GroupingParams& grouping) {
  std::string s;
  for (const auto& g : grouping.groups)
    for (const auto& st : g.structures) s += (s.empty() ? "" : ", ") + st;
  return s;
}

// The frame to reconstruct: `frame` itself, or, where breath-hold
// correction acts, the corrected copy (kept in `corrected`) with the
// estimate in `record` (left empty when there are no long-axis contours).
const Frame& corrected_frame(const ContourSet& set, const Frame& frame, const ReconParams& params,
                             std::optional<Frame>& corrected,
                             std::optional<BreathHoldResult>& record) {
  if (!params.points.breath_hold_correction) return frame;
  BreathHoldResult r = estimate_breath_hold_shifts(frame, set.source, params.breath_hold);
  if (r.lax_slices == 0 && r.warnings.empty()) return frame;
  corrected = apply_breath_hold_shifts(frame, r);
  record = std::move(r);
  return *corrected;
}

}  // namespace

std::vector<DensePointSet> frame_point_sets(const ContourSet& set, int frame_index,
                                            const ReconParams& params) {
  std::optional<Frame> corrected;
  std::optional<BreathHoldResult> record;
  const Frame& frame = corrected_frame(set, set.frame(frame_index), params, corrected, record);
  const PointSetParams pp = effective_point_params(set, params);
  std::vector<DensePointSet> out;
  for (const auto& group : params.grouping.groups) {
    const ContourStack stack = build_stack(frame, group, set.source, params.stack);
    if (stack.layers.empty()) continue;
    out.push_back(build_point_set(stack, pp));
  }
  return out;
}

FrameReconstruction reconstruct_frame(const ContourSet& set, int frame_index,
                                      const ReconParams& params) {
  const auto t_start = Clock::now();
  const std::string at = "'" + set.source + "': frame " + std::to_string(frame_index);
  FrameReconstruction r;
  r.frame = frame_index;
  std::optional<Frame> corrected;
  const Frame& frame =
      corrected_frame(set, set.frame(frame_index), params, corrected, r.breath_hold);
  if (r.breath_hold)
    for (const auto& w : r.breath_hold->warnings) r.warnings.push_back(w);
  const PointSetParams point_params = effective_point_params(set, params);
  std::vector<TriangleMesh> meshes;
  std::vector<std::optional<MeshValidity>> checked;
  for (const auto& group : params.grouping.groups) {
    // 1-3. Patient space, grouping, re-orientation: the group's stack.
    auto t = Clock::now();
    const ContourStack stack = build_stack(frame, group, set.source, params.stack);
    r.timings.stack_ms += ms_since(t);
    for (const auto& w : stack.warnings)
      if (std::find(r.warnings.begin(), r.warnings.end(), w) == r.warnings.end())
        r.warnings.push_back(w);
    if (stack.layers.empty()) continue;
    GroupSurface s = reconstruct_group(stack, point_params, params, at, r);
    r.groups.push_back(std::move(s.record));
    meshes.push_back(std::move(s.mesh));
    checked.push_back(s.validity);
  }
  if (meshes.empty())
    throw InvalidInputError(at + ": no contours of any reconstruction group (structures: " +
                            structures_of(params.grouping) + ")");

  // The groups combined into one model.
  auto t = Clock::now();
  r.mesh = meshes.size() == 1 ? std::move(meshes[0]) : mesh_union(meshes);
  r.timings.union_ms = ms_since(t);
  t = Clock::now();
  // A single group's remeshed surface was checked by the remeshing rule.
  r.validity = checked.size() == 1 && checked[0] ? *checked[0] : check_validity(r.mesh);
  r.timings.validity_ms = ms_since(t);
  if (!r.validity.valid())
    throw AlgorithmError(at + ": the reconstructed surface is not valid (" + r.validity.summary() +
                         ")");
  // One group: r.mesh is that group's mesh, whose volume is computed.
  r.volume_ml = meshes.size() == 1 ? r.groups.front().volume_ml : mesh_volume_ml(r.mesh);
  r.area_mm2 = mesh_area_mm2(r.mesh);

  // The clinical baseline on the same contours.
  try {
    DiscSummationParams dp;
    dp.structures = params.disc_structures;
    dp.repair_self_intersections = params.stack.repair_self_intersections;
    dp.duplicate_tolerance_mm = params.stack.duplicate_tolerance_mm;
    const auto ds = disc_summation_volume(frame, dp);
    r.disc_volume_ml = ds.volume_ml;
    r.contoured_slices = ds.contoured_slices;
  } catch (const InvalidInputError&) {
    r.disc_volume_ml = -1;
  }
  r.timings.total_ms = ms_since(t_start);
  return r;
}

FrameReconstruction reconstruct_frame(const ContourSet& set, int frame_index) {
  static const ReconParams defaults;
  return reconstruct_frame(set, frame_index, defaults);
}

std::vector<DensePointSet> frame_point_sets(const ContourSet& set, int frame_index) {
  static const ReconParams defaults;
  return frame_point_sets(set, frame_index, defaults);
}

std::vector<GroupPoints> frame_point_clouds(const ContourSet& set, int frame_index,
                                            const ReconParams& params) {
  std::vector<GroupPoints> out;
  for (const auto& ps : frame_point_sets(set, frame_index, params))
    out.push_back({ps.group, ps.to_cloud(), static_cast<int>(ps.planes.size())});
  return out;
}

BreathHoldResult frame_registration(const ContourSet& set, int frame_index,
                                    const ReconParams& params) {
  return estimate_breath_hold_shifts(set.frame(frame_index), set.source, params.breath_hold);
}

// ---- as JSON --------------------------------------------------------------------

void to_json(json& j, const FrameReconstruction& r) {
  j = {{"frame", r.frame},
       {"volume_ml", r.volume_ml},
       {"area_mm2", r.area_mm2},
       {"vertices", r.mesh.vertices.size()},
       {"triangles", r.mesh.triangles.size()},
       {"valid", r.validity.valid()},
       {"disc_volume_ml", r.disc_volume_ml},
       {"contoured_slices", r.contoured_slices},
       {"timings", r.timings},
       {"warnings", r.warnings},
       {"groups", r.groups}};
  if (r.breath_hold) j["breath_hold"] = *r.breath_hold;
}

}  // namespace rvbench::recon
