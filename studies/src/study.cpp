#include "studies/study.h"

#include <map>
#include <set>

#include "recon/contours/label_map.h"
#include "recon/contours/nifti_io.h"
#include "recon/contours/rtstruct_io.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "rvbench/format_kind.h"
#include "rvbench/json_fields.h"

namespace rvbench::studies {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const MethodRegistration* find_kind(const std::string& kind) {
  for (const auto& r : method_registry())
    if (r.kind == kind) return &r;
  return nullptr;
}

std::string known_kinds() {
  std::string s;
  for (const auto& r : method_registry()) s += (s.empty() ? "" : ", ") + r.kind;
  return s;
}

// One method entry: its kind's registration builds the backend.
Method parse_method(const json& jm, const std::string& w, const fs::path& base_dir,
                    std::set<std::string>& names) {
  Method m;
  m.kind = field_or<std::string>(jm, "kind", "", w);
  const MethodRegistration* reg = find_kind(m.kind);
  std::set<std::string> keys{"name", "kind"};
  for (const auto& k : reg ? reg->keys : std::vector<std::string>{"params"}) keys.insert(k);
  require_known_keys(jm, keys, w);
  m.name = field_or<std::string>(jm, "name", "", w);
  if (!reg)
    throw InvalidInputError(w + ": unknown method kind '" + m.kind + "' (known: " + known_kinds() +
                            ")");
  if (m.name.empty() || m.name.find('/') != std::string::npos ||
      m.name.find(',') != std::string::npos)
    throw InvalidInputError(w + ": every method needs a name without '/' or ','");
  if (!names.insert(m.name).second)
    throw InvalidInputError(w + ": method name '" + m.name + "' appears twice");
  m.backend = reg->make(MethodEntry{jm, m.name, w, base_dir});
  return m;
}

// The methods; `names` gets their names.
std::vector<Method> parse_methods(const json& j, const std::string& where, const fs::path& base_dir,
                                  std::set<std::string>& names) {
  if (!j.contains("methods") || !j["methods"].is_array() || j["methods"].empty())
    throw InvalidInputError(where + ": 'methods' must be a non-empty array");
  std::vector<Method> methods;
  for (std::size_t i = 0; i < j["methods"].size(); ++i) {
    // Messages name the entry as written: .methods[1] ("disc").
    const json& jm = j["methods"][i];
    std::string at = where + ".methods[" + std::to_string(i) + "]";
    if (jm.is_object() && jm.contains("name") && jm["name"].is_string())
      at += " (\"" + jm["name"].get<std::string>() + "\")";
    methods.push_back(parse_method(jm, at, base_dir, names));
  }
  return methods;
}

// Real-data inputs, relative paths from the study file's folder; each must
// exist. An input is a path, or {"path": ..., "labels": ...} for a label map,
// {"path": ..., "rois": ..., "images": ...} for an RT structure set.
void parse_inputs(const json& j, const std::string& where, const fs::path& base_dir, Study& s) {
  if (!j["inputs"].is_array()) throw InvalidInputError(where + ": 'inputs' must be an array");
  for (const auto& in : j["inputs"]) {
    std::string path;
    recon::InputOptions options;
    if (in.is_object()) {
      require_known_keys(in, {"path", "labels", "rois", "images"}, where + ".inputs");
      read_field(in, "path", path, where + ".inputs");
      read_field(in, "labels", options.labels, where + ".inputs");
      read_field(in, "rois", options.rois, where + ".inputs");
      read_field(in, "images", options.images, where + ".inputs");
      // Checked now, before any case runs.
      if (!options.labels.empty()) recon::parse_label_mapping(options.labels);
      if (!options.rois.empty()) recon::parse_roi_mapping(options.rois);
      if (!options.images.empty()) {
        fs::path images = options.images;
        if (images.is_relative()) images = base_dir / images;
        if (!fs::is_directory(images))
          throw InvalidInputError(where + ": image folder '" + options.images +
                                  "' is not a folder (looked at " + images.string() + ")");
        options.images = images.string();
      }
    } else if (in.is_string()) {
      path = in.get<std::string>();
    } else {
      throw InvalidInputError(where + ": 'inputs' must hold paths or {\"path\", \"labels\"}");
    }
    if (path.empty()) throw InvalidInputError(where + ": an input has no path");
    fs::path p = path;
    if (p.is_relative()) p = base_dir / p;
    if (!fs::exists(p))
      throw InvalidInputError(where + ": input '" + path + "' does not exist (looked at " +
                              p.string() + ")");
    if (recon::is_dicom_path(p) && options.rois.empty())
      throw InvalidInputError(where + ": input '" + path +
                              "' is an RT structure set: give it as {\"path\": ..., \"rois\": "
                              "\"RV=<ROI name>\", \"images\": \"<folder>\"}");
    if (recon::is_nifti_path(p) && options.labels.empty())
      throw InvalidInputError(where + ": input '" + path +
                              "' is a label map: give it as {\"path\": ..., \"labels\": "
                              "\"acdc\" | \"mnms\" | \"RV=1,...\"}");
    s.inputs.push_back(p.string());
    s.input_options.push_back(options);
  }
  if (s.inputs.empty()) throw InvalidInputError(where + ": 'inputs' is empty");
}

// The phantom subjects of a cohort (`w` names it in messages).
std::vector<phantoms::Subject> parse_cohort(const json& cohort, std::uint64_t seed,
                                            const std::string& w) {
  require_known_keys(cohort, {"kind", "n", "female_fraction", "subjects"}, w);
  const std::string kind = field_or<std::string>(cohort, "kind", "single", w);
  std::vector<phantoms::Subject> subjects;
  if (kind == "paper-table1") {
    subjects = phantoms::paper_table1_subjects();
    phantoms::draw_normal_volumes(subjects, seed);
  } else if (kind == "draw") {
    subjects = phantoms::draw_cohort(field_or<int>(cohort, "n", 10, w),
                                     field_or<double>(cohort, "female_fraction", 0.5, w), seed);
  } else if (kind == "single") {
    // No age or BSA (0: not given); the shape's own volumes.
    subjects = {phantoms::Subject{"subject-01", 'F', 0, 0.0, 800, 0, 0}};
  } else if (kind == "subjects") {
    if (!cohort.contains("subjects") || !cohort["subjects"].is_array() ||
        cohort["subjects"].empty())
      throw InvalidInputError(w + ": kind \"subjects\" needs a non-empty 'subjects' array");
    for (const auto& js : cohort["subjects"]) {
      phantoms::Subject sub;
      sub.id = field_or<std::string>(js, "id", "", w);
      const std::string sex = field_or<std::string>(js, "sex", "F", w);
      if (sex != "F" && sex != "M")
        throw InvalidInputError(w + ": 'sex' must be \"F\" or \"M\", got \"" + sex + "\"");
      sub.sex = sex[0];
      sub.age_years = field_or<int>(js, "age_years", 0, w);  // 0: not given
      sub.bsa_m2 = field_or<double>(js, "bsa_m2", 0, w);
      sub.rr_ms = field_or<double>(js, "rr_ms", 800, w);
      sub.edv_ml = field_or<double>(js, "edv_ml", 0, w);
      sub.esv_ml = field_or<double>(js, "esv_ml", 0, w);
      if (sub.id.empty()) throw InvalidInputError(w + ": every subject needs an id");
      subjects.push_back(sub);
    }
  } else {
    throw InvalidInputError(w + ": unknown cohort kind '" + kind +
                            "' (known: paper-table1, draw, single, subjects)");
  }
  return subjects;
}

// A variant's phantom: the base merged with its own. A mistake is named
// where it was written: in the top-level "phantom" when the base alone has
// it (or there are no variants), else in the variant.
phantoms::PhantomSpec variant_spec(const json& base, const json& merged, const std::string& where,
                                   const std::string& name, bool has_variants) {
  if (!has_variants) return phantoms::spec_from_json(merged, where + ".phantom");
  try {
    return phantoms::spec_from_json(merged, where + ".variants." + name + ".phantom");
  } catch (const InvalidInputError&) {
    phantoms::spec_from_json(base, where + ".phantom");  // throws when the mistake is there
    throw;
  }
}

// The phantom variants: each merged (JSON merge patch) into the base
// "phantom", parsed, and with build_shapes built and planned now, so that a
// bad shape or acquisition parameter is caught before any case runs.
std::vector<Variant> parse_variants(const json& j, std::uint64_t seed,
                                    const StudyParseOptions& options, const std::string& where) {
  const json base = j.value("phantom", json::object());
  std::vector<std::pair<std::string, json>> variant_specs;
  std::map<std::string, PhantomFormat> formats;
  if (j.contains("variants")) {
    for (const auto& jv : j["variants"]) {
      require_known_keys(jv, {"name", "phantom", "input_format"}, where + ".variants");
      json spec = base;
      spec.merge_patch(jv.value("phantom", json::object()));
      const std::string name = field_or<std::string>(jv, "name", "", where + ".variants");
      if (name.empty() || name.find('/') != std::string::npos)
        throw InvalidInputError(where + ".variants: every variant needs a name without '/'");
      variant_specs.emplace_back(name, spec);
      formats[name] = phantom_format_from_string(
          field_or<std::string>(jv, "input_format", "json", where + ".variants." + name),
          where + ".variants." + name + ".input_format");
    }
  } else {
    variant_specs.emplace_back("base", base);
  }
  std::vector<Variant> variants;
  std::set<std::string> vnames;
  for (const auto& [name, spec] : variant_specs) {
    if (!vnames.insert(name).second)
      throw InvalidInputError(where + ": variant '" + name + "' appears twice");
    Variant v;
    v.name = name;
    v.spec = variant_spec(base, spec, where, name, j.contains("variants"));
    v.spec.seed = seed;
    if (const auto f = formats.find(name); f != formats.end()) v.input_format = f->second;
    if (v.input_format == PhantomFormat::Nifti && v.spec.noise.any())
      throw InvalidInputError(where + ".variants." + name +
                              ": a label map is the truth shapes' rasterisation; observer noise "
                              "does not apply to input_format nifti");
    if (options.build_shapes) {
      const auto shape = phantoms::make_shape(v.spec.family, v.spec.shape_params);
      phantoms::plan_short_axis_stack(*shape, v.spec.acquisition);
    }
    phantoms::filling_fraction(v.spec.motion, 0);
    variants.push_back(std::move(v));
  }
  return variants;
}

Study parse_study_fields(const json& j, const std::string& where, const fs::path& base_dir,
                         const StudyParseOptions& options) {
  require_format_kind(j, "rvbench-study", where);
  require_known_keys(j,
                     {"format", "version", "name", "description", "seed", "cohort", "phantom",
                      "variants", "inputs", "methods", "reference", "frames", "surface_frames",
                      "surface_sample_spacing_mm", "save_meshes"},
                     where);
  if (field_or<std::string>(j, "format", "", where) != "rvbench-study")
    throw InvalidInputError(where + ": 'format' must be \"rvbench-study\"");
  const int version = field_or<int>(j, "version", -1, where);
  if (version != kStudyFormatVersion)
    throw InvalidInputError(where + ": unknown study version " + std::to_string(version) +
                            " (this build reads version " + std::to_string(kStudyFormatVersion) +
                            ")");
  Study s;
  s.source = j;
  s.name = field_or<std::string>(j, "name", "", where);
  if (s.name.empty()) throw InvalidInputError(where + ": 'name' is required");
  s.seed = field_or<std::uint64_t>(j, "seed", 1, where);
  s.reference = field_or<std::string>(j, "reference", "truth", where);
  const std::string frames = j.contains("frames") && j["frames"].is_array()
                                 ? "list"
                                 : field_or<std::string>(j, "frames", "all", where);
  read_field(j, "save_meshes", s.save_meshes, where);
  const std::string surface_frames = field_or<std::string>(j, "surface_frames", "ed-es", where);
  s.surface_sample_spacing_mm = field_or<double>(j, "surface_sample_spacing_mm", 1.0, where);
  if (frames == "all")
    s.frames = FrameSelection::All;
  else if (frames == "ed-es")
    s.frames = FrameSelection::EdEs;
  else if (frames == "list")
    s.frames = FrameSelection::List;
  else
    throw InvalidInputError(where +
                            ": 'frames' must be \"all\", \"ed-es\" or a list of frame indices");
  if (s.frames == FrameSelection::List) {
    read_field(j, "frames", s.frame_list, where);
    std::set<int> seen;
    for (int f : s.frame_list)
      if (f < 0 || !seen.insert(f).second)
        throw InvalidInputError(where + ": 'frames' must list distinct frame indices >= 0");
    if (s.frame_list.empty()) throw InvalidInputError(where + ": 'frames' lists no frame");
  }
  if (surface_frames == "ed-es")
    s.surface_frames = SurfaceFrames::EdEs;
  else if (surface_frames == "all")
    s.surface_frames = SurfaceFrames::All;
  else if (surface_frames == "none")
    s.surface_frames = SurfaceFrames::None;
  else
    throw InvalidInputError(where + ": 'surface_frames' must be \"all\", \"ed-es\" or \"none\"");
  if (!(s.surface_sample_spacing_mm > 0))
    throw InvalidInputError(where + ": 'surface_sample_spacing_mm' must be > 0");

  std::set<std::string> names;
  s.methods = parse_methods(j, where, base_dir, names);
  if (j.contains("inputs")) {
    parse_inputs(j, where, base_dir, s);
    if (j.contains("phantom") || j.contains("cohort") || j.contains("variants"))
      throw InvalidInputError(where +
                              ": a study has either 'inputs' or a phantom cohort, not both");
    if (s.reference == "truth")
      throw InvalidInputError(where +
                              ": real inputs have no truth; set 'reference' to a method name");
  } else {
    s.subjects =
        parse_cohort(j.value("cohort", json{{"kind", "single"}}), s.seed, where + ".cohort");
    s.variants = parse_variants(j, s.seed, options, where);
  }
  if (s.reference != "truth" && !names.count(s.reference))
    throw InvalidInputError(where + ": reference '" + s.reference +
                            "' is neither \"truth\" nor a method name");
  return s;
}

}  // namespace

Study parse_study(const json& j, const std::string& where, const fs::path& base_dir,
                  const StudyParseOptions& options) {
  try {
    return parse_study_fields(j, where, base_dir, options);
  } catch (const json::exception& e) {
    // A value of an unexpected JSON type or shape that a field check missed
    // (found by fuzz_study): still an input error naming the file.
    throw InvalidInputError(where + ": malformed study (" + e.what() + ")");
  }
}

Study read_study(const fs::path& path) {
  json j;
  try {
    j = json::parse(read_text_file(path));
  } catch (const json::exception& e) {
    throw InvalidInputError("'" + path.string() + "': not valid JSON (" + e.what() + ")");
  }
  const std::string where =
      std::string("'") + path.string() + "'";  // (not "x" + string&&: a false g++ 12 -Wrestrict)
  try {
    // A bare file name's folder is the working directory ("", which
    // std::filesystem cannot make absolute, would fail every external case).
    return parse_study(j, where, path.has_parent_path() ? path.parent_path() : fs::path("."));
  } catch (const InvalidInputError& e) {
    // Errors raised deeper (phantom, acquisition, cohort) do not know the file.
    const std::string what = e.what();
    if (what.find(where) != std::string::npos) throw;
    throw InvalidInputError(where + ": " + what);
  }
}

}  // namespace rvbench::studies
