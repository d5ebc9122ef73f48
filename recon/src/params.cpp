// Parameter validation and the parameters as JSON: every check a value
// gets when --params or a study method's "params" is read, and again when a
// stage is called directly.
#include "recon/params.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "rvbench/errors.h"
#include "rvbench/json_fields.h"

namespace rvbench::recon {
using nlohmann::json;

namespace {
bool finite_positive(double x) { return std::isfinite(x) && x > 0; }
}  // namespace

DelaunayBackend delaunay_backend_from_string(const std::string& name) {
  return enum_from_string<DelaunayBackend>(name, "Delaunay backend (tetgen or cgal)");
}

std::string to_string(DelaunayBackend b) { return enum_to_string(b); }

nlohmann::json to_json(const GroupingParams& p) {
  nlohmann::json groups = nlohmann::json::array();
  for (const auto& g : p.groups) groups.push_back({{"name", g.name}, {"structures", g.structures}});
  return groups;
}

void read_json(const nlohmann::json& j, GroupingParams& p, const std::string& w) {
  p.groups.clear();
  if (!j.is_array()) throw InvalidInputError(w + ": 'groups' must be an array");
  for (const auto& g : j) {
    StructureGroup sg;
    require_known_keys(g, {"name", "structures"}, w + ".groups");
    read_field(g, "name", sg.name, w + ".groups");
    read_field(g, "structures", sg.structures, w + ".groups");
    if (sg.structures.empty())
      throw InvalidInputError(w + ": group '" + sg.name + "' has no structures");
    p.groups.push_back(sg);
  }
}

void validate(const StackParams& p) {
  if (!(p.resample_spacing_mm > 0) || !std::isfinite(p.resample_spacing_mm))
    throw InvalidInputError("resample_spacing_mm must be finite and > 0");
  if (!(p.duplicate_tolerance_mm >= 0) || !std::isfinite(p.duplicate_tolerance_mm))
    throw InvalidInputError("duplicate_tolerance_mm must be finite and >= 0");
  if (!(p.min_point_spacing_mm >= 0) || !std::isfinite(p.min_point_spacing_mm))
    throw InvalidInputError("min_point_spacing_mm must be finite and >= 0");
  if (!(p.parallel_tolerance_deg >= 0 && p.parallel_tolerance_deg < 90))
    throw InvalidInputError("parallel_tolerance_deg must lie in [0, 90)");
  if (!(p.long_axis_min_angle_deg >= 0 && p.long_axis_min_angle_deg < 90))
    throw InvalidInputError("long_axis_min_angle_deg must lie in [0, 90)");
  if (!(p.long_axis_max_gap_mm >= 0) || !std::isfinite(p.long_axis_max_gap_mm))
    throw InvalidInputError("long_axis_max_gap_mm must be finite and >= 0");
  if (!(p.base_landmark_max_distance_mm >= 0) || !std::isfinite(p.base_landmark_max_distance_mm))
    throw InvalidInputError("base_landmark_max_distance_mm must be finite and >= 0");
}

void validate(const BreathHoldParams& p) {
  for (double v : {p.huber_mm, p.max_shift_mm, p.max_residual_mm})
    if (!std::isfinite(v) || !(v > 0))
      throw InvalidInputError(
          "breath-hold correction: huber_mm, max_shift_mm and max_residual_mm must be > 0");
  if (!(p.min_plane_angle_deg >= 0 && p.min_plane_angle_deg < 90))
    throw InvalidInputError("breath-hold correction: min_plane_angle_deg must lie in [0, 90)");
  if (p.min_crossings < 2)
    throw InvalidInputError("breath-hold correction: min_crossings must be >= 2");
}

void validate(const CutPlaneParams& p) {
  if (!finite_positive(p.line_tolerance_mm) || !finite_positive(p.min_chord_mm) ||
      !finite_positive(p.grid_mm))
    throw InvalidInputError(
        "cut planes: line_tolerance_mm, min_chord_mm and grid_mm must be finite and > 0");
  if (!(p.max_angle_deg >= 0 && p.max_angle_deg < 90))
    throw InvalidInputError("cut planes: max_angle_deg must lie in [0, 90)");
  if (p.min_layers < 2) throw InvalidInputError("cut planes: min_layers must be >= 2");
  if (!(p.max_tilt_deg > 0 && p.max_tilt_deg < 90))
    throw InvalidInputError("cut planes: max_tilt_deg must lie in (0, 90)");
  if (!finite_positive(p.support_tolerance_mm))
    throw InvalidInputError("cut planes: support_tolerance_mm must be finite and > 0");
  if (!finite_positive(p.partial_max_vertex_spacing_mm))
    throw InvalidInputError("cut planes: partial_max_vertex_spacing_mm must be finite and > 0");
}

void validate(const PointSetParams& p) {
  if (!(p.base_extension_fraction >= 0 && p.base_extension_fraction <= 2))
    throw InvalidInputError("base_extension_fraction must lie in [0, 2]");
  if (!(p.apex_min_fraction >= 0 && p.apex_max_fraction >= p.apex_min_fraction))
    throw InvalidInputError("apex fractions must satisfy 0 <= min <= max");
  if (!(p.apex_tip_fraction > 0 && p.apex_tip_fraction <= 1))
    throw InvalidInputError("apex_tip_fraction must lie in (0, 1]");
  if (!(p.proximity_match_fraction >= 0))
    throw InvalidInputError("proximity_match_fraction must be >= 0");
  if (!(p.normal_weight >= 0) || !std::isfinite(p.normal_weight))
    throw InvalidInputError("normal_weight must be finite and >= 0");
  if (!(p.sweep_slope >= 0) || !std::isfinite(p.sweep_slope))
    throw InvalidInputError("sweep_slope must be finite and >= 0 (0: no sweep)");
  validate(p.cut_planes);
}

void validate(const GraphCutParams& p) {
  if (!(p.alpha_mm >= 0)) throw InvalidInputError("graph cut: alpha_mm must be >= 0");
  if (!(p.box_padding_mm > 0)) throw InvalidInputError("graph cut: box_padding_mm must be > 0");
  if (!(p.apex_axis_end_fraction > 0.05 && p.apex_axis_end_fraction <= 1))
    throw InvalidInputError("graph cut: apex_axis_end_fraction must be in (0.05, 1]");
  if (!(p.dome_margin_mm >= 0)) throw InvalidInputError("graph cut: dome_margin_mm must be >= 0");
}

void validate(const HcSmoothingParams& p) {
  if (p.iterations < 0) throw InvalidInputError("HC smoothing: iterations must be >= 0");
  if (!(p.alpha >= 0 && p.alpha <= 1))
    throw InvalidInputError("HC smoothing: alpha must lie in [0, 1]");
  if (!(p.beta >= 0 && p.beta <= 1))
    throw InvalidInputError("HC smoothing: beta must lie in [0, 1]");
}

void validate(const RemeshParams& p) {
  if (!finite_positive(p.target_edge_mm))
    throw InvalidInputError("remeshing: target_edge_mm must be finite and > 0");
  if (p.iterations < 1) throw InvalidInputError("remeshing: iterations must be >= 1");
  if (p.relaxation_steps < 0) throw InvalidInputError("remeshing: relaxation_steps must be >= 0");
}

void validate(const VolumeRestoreParams& p) {
  if (p.max_iterations < 1)
    throw InvalidInputError("volume restoration: max_iterations must be >= 1");
}

void validate(const LowAngleCleanupParams& p) {
  const std::string at = "low-angle clean-up: ";
  if (!(p.min_angle_deg > 0 && p.min_angle_deg < 60))
    throw InvalidInputError(at + "min_angle_deg must lie in (0, 60)");
  if (!(p.max_normal_change_deg > 0 && p.max_normal_change_deg <= 90))
    throw InvalidInputError(at + "max_normal_change_deg must lie in (0, 90]");
  if (!std::all_of(p.retry_normal_change_deg.begin(), p.retry_normal_change_deg.end(),
                   [](double n) { return n >= 0 && n <= 90; }))
    throw InvalidInputError(at + "retry_normal_change_deg must hold angles in [0, 90]");
  if (!(p.spike_angle_sum_deg >= 0 && p.spike_angle_sum_deg <= 360))
    throw InvalidInputError(at + "spike_angle_sum_deg must lie in [0, 360]");
  const std::pair<const char*, double> non_negative[] = {
      {"retry_spike_volume_mm3", p.retry_spike_volume_mm3},
      {"retry_surface_offset_mm", p.retry_surface_offset_mm},
      {"max_surface_offset_mm", p.max_surface_offset_mm},
      {"max_spike_volume_mm3", p.max_spike_volume_mm3}};
  for (const auto& [name, v] : non_negative)
    if (!(v >= 0)) throw InvalidInputError(at + name + " must be >= 0");
  if (p.max_passes < 0) throw InvalidInputError(at + "max_passes must be >= 0");
  if (p.max_tip_faces < 0) throw InvalidInputError(at + "max_tip_faces must be >= 0");
}

namespace {
// A section of the parameters, strictly, then validated where the section
// has a validate().
template <class T>
void read_section(const json& j, T& p, const std::string& where) {
  read_strict(j, p, where);
  if constexpr (requires { validate(p); }) {
    try {
      validate(p);
    } catch (const InvalidInputError& e) {
      throw InvalidInputError(where + ": " + e.what());
    }
  }
}
}  // namespace

json to_json(const ReconParams& p) {
  return {{"groups", to_json(p.grouping)},
          {"stack", p.stack},
          {"points", p.points},
          {"cut", p.cut},
          {"smoothing", p.smoothing},
          {"remesh", p.remesh},
          {"low_angle", p.low_angle},
          {"volume_restore", p.volume_restore},
          {"breath_hold", p.breath_hold},
          {"disc_structures", p.disc_structures}};
}

ReconParams preset_params(const std::string& name, const std::string& w) {
  ReconParams p;
  if (name == "default") return p;
  if (name == "paper") {  // the published method: stays as it is when the defaults move
    p.volume_restore.enabled = false;
    p.cut.dome_inside = false;
    return p;
  }
  if (name == "volume-restore") {
    p.volume_restore.enabled = true;
    return p;
  }
  throw InvalidInputError(w + ": unknown parameter preset '" + name +
                          "' (default, paper or volume-restore)");
}

ReconParams recon_params_from_json(const json& j, const std::string& w) {
  if (j.is_string()) return preset_params(j.get<std::string>(), w);
  ReconParams p;
  if (j.is_object() && j.contains("preset")) {
    if (!j["preset"].is_string()) throw InvalidInputError(w + ".preset: must be a preset name");
    p = preset_params(j["preset"].get<std::string>(), w + ".preset");
  }
  if (j.is_object() && j.contains("smooth"))
    throw InvalidInputError(w + ": 'smooth' is now 'smoothing': {\"enabled\": true|false}");
  require_known_keys(j,
                     {"preset", "groups", "stack", "points", "cut", "smoothing", "remesh",
                      "low_angle", "volume_restore", "breath_hold", "disc_structures"},
                     w);
  if (j.contains("groups")) read_json(j["groups"], p.grouping, w);
  if (j.contains("stack")) read_section(j["stack"], p.stack, w + ".stack");
  if (j.contains("points")) read_section(j["points"], p.points, w + ".points");
  if (j.contains("cut")) read_section(j["cut"], p.cut, w + ".cut");
  if (j.contains("smoothing")) read_section(j["smoothing"], p.smoothing, w + ".smoothing");
  if (j.contains("remesh")) read_section(j["remesh"], p.remesh, w + ".remesh");
  if (j.contains("low_angle")) read_section(j["low_angle"], p.low_angle, w + ".low_angle");
  if (j.contains("volume_restore"))
    read_section(j["volume_restore"], p.volume_restore, w + ".volume_restore");
  if (j.contains("breath_hold")) read_section(j["breath_hold"], p.breath_hold, w + ".breath_hold");
  read_field(j, "disc_structures", p.disc_structures, w);
  return p;
}

}  // namespace rvbench::recon
