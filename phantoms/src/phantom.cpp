#include "phantoms/phantom.h"

#include <cmath>
#include <set>

#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "rvbench/json_fields.h"

namespace rvbench::phantoms {
using Eigen::Affine3d;
using Eigen::Vector3d;
using nlohmann::json;

namespace {

json vec3(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Vector3d vec3(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}
json affine(const Affine3d& m) {
  json a = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(m.matrix()(r, c));
  return a;
}
Affine3d affine(const json& j) {
  Affine3d m = Affine3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      m.matrix()(r, c) = j.at(static_cast<std::size_t>(4 * r + c)).get<double>();
  return m;
}

json subject_json(const Subject& s) {
  return {{"id", s.id},
          {"sex", std::string(1, s.sex)},
          {"age_years", s.age_years},
          {"bsa_m2", s.bsa_m2},
          {"rr_ms", s.rr_ms},
          {"edv_ml", s.edv_ml},
          {"esv_ml", s.esv_ml}};
}
Subject subject_from(const json& j) {
  Subject s;
  s.id = j.at("id").get<std::string>();
  s.sex = j.at("sex").get<std::string>().at(0);
  s.age_years = j.at("age_years").get<int>();
  s.bsa_m2 = j.at("bsa_m2").get<double>();
  s.rr_ms = j.at("rr_ms").get<double>();
  s.edv_ml = j.at("edv_ml").get<double>();
  s.esv_ml = j.at("esv_ml").get<double>();
  return s;
}

}  // namespace

std::unique_ptr<Shape> Truth::frame_shape(int frame) const {
  return frame_shape(frame, *shape_from_json(ed_shape));
}

std::unique_ptr<Shape> Truth::frame_shape(int frame, const Shape& ed) const {
  for (const auto& f : frames)
    if (f.index == frame) return ed.transformed(f.map_from_ed);
  throw InvalidInputError("truth: no frame " + std::to_string(frame));
}

PhantomSeries generate_series(const PhantomSpec& spec, const Subject& subject, int subject_index) {
  if (spec.motion.frames < 1 || spec.motion.frames > 1000)
    throw InvalidInputError("phantom: frames must be between 1 and 1000, got " +
                            std::to_string(spec.motion.frames));
  if (!(subject.rr_ms > 0))
    throw InvalidInputError("phantom: subject '" + subject.id + "' needs an RR interval > 0");
  const auto base = make_shape(spec.family, spec.shape_params);
  const double v0 = base->volume_ml();
  const double edv = subject.edv_ml > 0 ? subject.edv_ml : v0;
  const double esv = subject.esv_ml > 0 ? subject.esv_ml : 0.45 * edv;
  if (!(esv < edv)) throw InvalidInputError("phantom: subject '" + subject.id + "' has ESV >= EDV");
  // Scale about the apex to the target EDV: volume scales by k^3 exactly.
  const double k = std::cbrt(edv / v0);
  Affine3d scale = Affine3d::Identity();
  scale.linear() *= k;
  scale.translation() = base->apex() - k * base->apex();
  const auto ed = base->transformed(scale);
  const auto stack = plan_short_axis_stack(*ed, spec.acquisition);
  const auto lax_planes = spec.long_axis.any()
                              ? plan_long_axis_planes(*ed, stack, spec.acquisition, spec.long_axis,
                                                      spec.seed, subject_index)
                              : std::vector<LongAxisPlane>{};

  PhantomSeries series;
  auto& set = series.contours;
  set.source = "phantom:" + spec.family + ":" + subject.id;
  set.metadata["generator"] = "rvbench phantom";
  set.metadata["family"] = spec.family;
  set.metadata["subject"] = subject.id;
  set.metadata["seed"] = std::to_string(spec.seed);
  // The planner orders slices from the base toward the apex.
  set.metadata["base_end"] = "first";
  auto& truth = series.truth;
  truth.subject = subject;
  truth.subject.edv_ml = edv;
  truth.subject.esv_ml = esv;
  truth.ed_shape = ed->to_json();
  double min_volume = 1e300;
  for (int f = 0; f < spec.motion.frames; ++f) {
    const double volume = frame_volume_ml(spec.motion, f, edv, esv);
    const Affine3d map =
        motion_map(ed->apex(), ed->long_axis(), volume / edv, spec.motion.longitudinal_share);
    const auto shape = ed->transformed(map);
    Frame frame;
    frame.index = f;
    frame.time_ms = subject.rr_ms * f / spec.motion.frames;
    frame.slices = acquire_contours(*shape, stack, spec.acquisition);
    if (spec.noise.any())
      apply_observer_noise(frame.slices, spec.noise, spec.seed, subject_index, f);
    if (!lax_planes.empty()) {
      auto lax = acquire_long_axis(*shape, lax_planes, spec.acquisition);
      // The observer's radial noise and bias on the long-axis contours too;
      // their breath-hold offsets are the planes' own (no short-axis shift,
      // no basal drop), and their streams apart from the short-axis slices'.
      ObserverNoiseParams lax_noise = spec.noise;
      lax_noise.shift_sd_mm = 0;
      lax_noise.basal_drop_probability = 0;
      if (lax_noise.any()) apply_observer_noise(lax, lax_noise, spec.seed, subject_index, f, 1000);
      for (auto& s : lax) frame.slices.push_back(std::move(s));
    }
    set.frames.push_back(std::move(frame));
    FrameTruth ft;
    ft.index = f;
    ft.time_ms = *set.frames.back().time_ms;
    ft.volume_ml = shape->volume_ml();
    ft.apex = shape->apex();
    ft.map_from_ed = map;
    if (ft.volume_ml < min_volume) {
      min_volume = ft.volume_ml;
      truth.es_frame = f;
    }
    truth.frames.push_back(ft);
  }
  truth.ed_frame = 0;
  truth.parameters = spec_to_json(spec);
  truth.parameters["subject_index"] = subject_index;
  return series;
}

json truth_to_json(const Truth& t) {
  json frames = json::array();
  for (const auto& f : t.frames)
    frames.push_back({{"index", f.index},
                      {"time_ms", f.time_ms},
                      {"volume_ml", f.volume_ml},
                      {"apex", vec3(f.apex)},
                      {"map_from_ed", affine(f.map_from_ed)}});
  return {{"format", "rvbench-truth"},
          {"version", 1},
          {"notes",
           "subject.edv_ml and subject.esv_ml are the cycle's target volumes at the exact ED and "
           "ES times; the truth to compare a frame's reconstruction with is that frame's "
           "frames[].volume_ml (the ES time falls between frames). subject.age_years and bsa_m2 "
           "are 0 for a subject without them (a single phantom)."},
          {"subject", subject_json(t.subject)},
          {"ed_frame", t.ed_frame},
          {"es_frame", t.es_frame},
          {"ed_shape", t.ed_shape},
          {"frames", frames},
          {"parameters", t.parameters}};
}

Truth truth_from_json(const json& j, const std::string& source) {
  try {
    if (j.at("format").get<std::string>() != "rvbench-truth")
      throw InvalidInputError("'" + source + "': not an rvbench truth file");
    if (j.at("version").get<int>() != 1)
      throw InvalidInputError("'" + source + "': unknown truth version");
    Truth t;
    t.subject = subject_from(j.at("subject"));
    t.ed_frame = j.at("ed_frame").get<int>();
    t.es_frame = j.at("es_frame").get<int>();
    t.ed_shape = j.at("ed_shape");
    t.parameters = j.value("parameters", json::object());
    for (const auto& f : j.at("frames")) {
      FrameTruth ft;
      ft.index = f.at("index").get<int>();
      ft.time_ms = f.at("time_ms").get<double>();
      ft.volume_ml = f.at("volume_ml").get<double>();
      ft.apex = vec3(f.at("apex"));
      ft.map_from_ed = affine(f.at("map_from_ed"));
      t.frames.push_back(ft);
    }
    return t;
  } catch (const json::exception& e) {
    throw InvalidInputError("'" + source + "': malformed truth file (" + e.what() + ")");
  }
}

void write_truth(const std::filesystem::path& path, const Truth& truth) {
  write_file_atomically(path, truth_to_json(truth).dump(1) + "\n");
}

Truth read_truth(const std::filesystem::path& path) {
  json j;
  try {
    j = json::parse(read_text_file(path));
  } catch (const json::parse_error& e) {
    throw InvalidInputError("'" + path.string() + "': not valid JSON (" + e.what() + ")");
  }
  return truth_from_json(j, path.string());
}

json spec_to_json(const PhantomSpec& s) {
  const auto& a = s.acquisition;
  json out = {{"family", s.family},
              {"shape_params", s.shape_params},
              {"seed", s.seed},
              {"motion",
               {{"frames", s.motion.frames},
                {"es_fraction", s.motion.es_fraction},
                {"longitudinal_share", s.motion.longitudinal_share}}},
              {"acquisition",
               {{"slice_thickness_mm", a.slice_thickness_mm},
                {"slice_gap_mm", a.slice_gap_mm},
                {"pixel_spacing_mm", {a.pixel_spacing_mm[0], a.pixel_spacing_mm[1]}},
                {"rows", a.rows},
                {"columns", a.columns},
                {"slice_count", a.slice_count},
                {"stack_offset_mm", a.stack_offset_mm},
                {"stack_tilt_deg", a.stack_tilt_deg},
                {"mode", a.mode == ContourMode::Exact ? "exact" : "rasterised"},
                {"contour_spacing_mm", a.contour_spacing_mm},
                {"raster_subrows", a.raster_subrows},
                {"raster_depth_samples", a.raster_depth_samples},
                {"structure", a.structure}}},
              {"noise",
               {{"radial_sd_mm", s.noise.radial_sd_mm},
                {"radial_modes", s.noise.radial_modes},
                {"bias_sd_mm", s.noise.bias_sd_mm},
                {"shift_sd_mm", s.noise.shift_sd_mm},
                {"basal_drop_probability", s.noise.basal_drop_probability}}}};
  // Written only when there are long-axis views: older truth files stay as they were.
  if (s.long_axis.any())
    out["long_axis"] = {{"angles_deg", s.long_axis.angles_deg},
                        {"shift_sd_mm", s.long_axis.shift_sd_mm},
                        {"through_plane_sd_mm", s.long_axis.through_plane_sd_mm}};
  return out;
}

PhantomSpec spec_from_json(const json& j, const std::string& where) {
  PhantomSpec s;
  require_known_keys(
      j, {"family", "shape_params", "seed", "motion", "acquisition", "noise", "long_axis"}, where);
  read_field(j, "family", s.family, where);
  if (j.contains("shape_params")) s.shape_params = j["shape_params"];
  read_field(j, "seed", s.seed, where);
  if (j.contains("motion")) {
    const auto& m = j["motion"];
    require_known_keys(m, {"frames", "es_fraction", "longitudinal_share"}, where + ".motion");
    read_field(m, "frames", s.motion.frames, where + ".motion");
    read_field(m, "es_fraction", s.motion.es_fraction, where + ".motion");
    read_field(m, "longitudinal_share", s.motion.longitudinal_share, where + ".motion");
  }
  if (j.contains("acquisition")) {
    const auto& a = j["acquisition"];
    const std::string w = where + ".acquisition";
    require_known_keys(
        a,
        {"slice_thickness_mm", "slice_gap_mm", "pixel_spacing_mm", "rows", "columns", "slice_count",
         "stack_offset_mm", "stack_tilt_deg", "mode", "contour_spacing_mm", "raster_subrows",
         "raster_depth_samples", "structure"},
        w);
    auto& q = s.acquisition;
    read_field(a, "slice_thickness_mm", q.slice_thickness_mm, w);
    read_field(a, "slice_gap_mm", q.slice_gap_mm, w);
    if (a.contains("pixel_spacing_mm")) {
      std::vector<double> ps;
      read_field(a, "pixel_spacing_mm", ps, w);
      if (ps.size() != 2)
        throw InvalidInputError(w + ": 'pixel_spacing_mm' must hold [row, column] spacing");
      q.pixel_spacing_mm = {ps[0], ps[1]};
    }
    read_field(a, "rows", q.rows, w);
    read_field(a, "columns", q.columns, w);
    read_field(a, "slice_count", q.slice_count, w);
    read_field(a, "stack_offset_mm", q.stack_offset_mm, w);
    read_field(a, "stack_tilt_deg", q.stack_tilt_deg, w);
    std::string mode = "exact";
    read_field(a, "mode", mode, w);
    if (mode == "exact")
      q.mode = ContourMode::Exact;
    else if (mode == "rasterised" || mode == "rasterized")
      q.mode = ContourMode::Rasterised;
    else
      throw InvalidInputError(w + ": 'mode' must be \"exact\" or \"rasterised\"");
    read_field(a, "contour_spacing_mm", q.contour_spacing_mm, w);
    read_field(a, "raster_subrows", q.raster_subrows, w);
    read_field(a, "raster_depth_samples", q.raster_depth_samples, w);
    read_field(a, "structure", q.structure, w);
  }
  if (j.contains("noise")) {
    const auto& n = j["noise"];
    const std::string w = where + ".noise";
    require_known_keys(
        n, {"radial_sd_mm", "radial_modes", "bias_sd_mm", "shift_sd_mm", "basal_drop_probability"},
        w);
    read_field(n, "bias_sd_mm", s.noise.bias_sd_mm, w);
    read_field(n, "radial_sd_mm", s.noise.radial_sd_mm, w);
    read_field(n, "radial_modes", s.noise.radial_modes, w);
    read_field(n, "shift_sd_mm", s.noise.shift_sd_mm, w);
    read_field(n, "basal_drop_probability", s.noise.basal_drop_probability, w);
  }
  if (j.contains("long_axis")) {
    const auto& l = j["long_axis"];
    const std::string w = where + ".long_axis";
    require_known_keys(l, {"angles_deg", "shift_sd_mm", "through_plane_sd_mm"}, w);
    read_field(l, "angles_deg", s.long_axis.angles_deg, w);
    read_field(l, "shift_sd_mm", s.long_axis.shift_sd_mm, w);
    read_field(l, "through_plane_sd_mm", s.long_axis.through_plane_sd_mm, w);
  }
  return s;
}

}  // namespace rvbench::phantoms
