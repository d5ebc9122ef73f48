#include "commands.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "metrics/mesh_io.h"
#include "metrics/validity.h"
#include "phantoms/acquisition.h"
#include "phantoms/phantom.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/phantom_export.h"

namespace rvbench::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json parse_json_argument(const std::string& text, const std::string& what) {
  std::string body = text;
  if (!body.empty() && body[0] == '@') body = read_text_file(body.substr(1));
  try {
    return json::parse(body);
  } catch (const json::parse_error& e) {
    throw InvalidInputError(what + " is not valid JSON: " + e.what());
  }
}

void write_phantom_outputs(const phantoms::PhantomSeries& series,
                           const phantoms::AcquisitionParams& acquisition,
                           const std::string& format, const fs::path& out, bool meshes,
                           bool all_meshes, double mesh_edge_mm) {
  studies::write_phantom_input(series, acquisition,
                               studies::phantom_format_from_string(format, "--format"), out);
  phantoms::write_truth(out / "truth.json", series.truth);
  if (!meshes) return;
  for (const auto& f : series.truth.frames) {
    if (!all_meshes && f.index != series.truth.ed_frame && f.index != series.truth.es_frame)
      continue;
    char name[64];
    std::snprintf(name, sizeof name, "reference/frame_%03d.vtp", f.index);
    const TriangleMesh mesh = series.truth.frame_shape(f.index)->reference_mesh(mesh_edge_mm);
    write_mesh(out / name, mesh);
    const MeshValidity v = check_validity(mesh);
    if (!v.valid())
      std::cerr << "warning: " << (out / name).string() << ": the reference mesh at "
                << mesh_edge_mm << " mm is not a valid surface (" << v.summary()
                << "); try another --mesh-edge\n";
  }
}

// The options of `rvbench phantom`.
struct PhantomOptions {
  std::string out;
  std::string spec_file;
  std::string family = "crescent-rv";
  std::string params;
  std::string cohort;
  std::uint64_t seed = 1;
  int frames = 25;
  double thickness = 8, gap = 0;
  std::vector<double> pixel{1.46, 1.46};
  std::string mode = "exact";
  std::string format = "json";
  double edv = 0, esv = 0;
  double radial = 0, shift = 0, basal = 0;
  double mesh_edge = 1.0;
  bool no_meshes = false, all_meshes = false;
};

// The phantom spec: the --spec file, the flags given on top of it.
phantoms::PhantomSpec phantom_spec(const PhantomOptions& o, const CLI::App& cmd) {
  phantoms::PhantomSpec spec;
  if (!o.spec_file.empty())
    spec =
        phantoms::spec_from_json(parse_json_argument("@" + o.spec_file, o.spec_file), o.spec_file);
  if (cmd.count("--shape") || o.spec_file.empty()) spec.family = o.family;
  if (!o.params.empty()) spec.shape_params = parse_json_argument(o.params, "--params");
  if (cmd.count("--seed")) spec.seed = o.seed;
  if (cmd.count("--frames") || o.spec_file.empty()) spec.motion.frames = o.frames;
  if (cmd.count("--slice-thickness")) spec.acquisition.slice_thickness_mm = o.thickness;
  if (cmd.count("--gap")) spec.acquisition.slice_gap_mm = o.gap;
  if (cmd.count("--pixel")) spec.acquisition.pixel_spacing_mm = {o.pixel[0], o.pixel[1]};
  if (cmd.count("--mode")) {
    if (o.mode == "exact")
      spec.acquisition.mode = phantoms::ContourMode::Exact;
    else if (o.mode == "rasterised" || o.mode == "rasterized")
      spec.acquisition.mode = phantoms::ContourMode::Rasterised;
    else
      throw InvalidInputError("--mode must be exact or rasterised");
  }
  if (cmd.count("--noise-radial-mm")) spec.noise.radial_sd_mm = o.radial;
  if (cmd.count("--noise-shift-mm")) spec.noise.shift_sd_mm = o.shift;
  if (cmd.count("--basal-drop")) spec.noise.basal_drop_probability = o.basal;
  studies::phantom_format_from_string(o.format, "--format");
  return spec;
}

// Writes the phantom (one subject, or the paper's cohort) and prints its volumes.
void run_phantom(const PhantomOptions& o, const CLI::App& cmd) {
  const phantoms::PhantomSpec spec = phantom_spec(o, cmd);
  const fs::path out = o.out;
  if (o.cohort.empty()) {
    phantoms::Subject subject;
    subject.id = "subject-01";
    subject.edv_ml = o.edv;
    subject.esv_ml = o.esv;
    const auto series = phantoms::generate_series(spec, subject, 0);
    write_phantom_outputs(series, spec.acquisition, o.format, out, !o.no_meshes, o.all_meshes,
                          o.mesh_edge);
    std::cout << "phantom " << spec.family << ": " << series.contours.frames.size()
              << " frames, EDV " << series.truth.frames[series.truth.ed_frame].volume_ml
              << " mL (frame " << series.truth.ed_frame << "), ESV "
              << series.truth.frames[series.truth.es_frame].volume_ml << " mL (frame "
              << series.truth.es_frame << ") -> " << out.string() << "\n";
    return;
  }
  if (o.cohort != "paper") throw InvalidInputError("--cohort: only 'paper' is known");
  auto subjects = phantoms::paper_table1_subjects();
  phantoms::draw_normal_volumes(subjects, spec.seed);
  for (std::size_t k = 0; k < subjects.size(); ++k) {
    const auto series = phantoms::generate_series(spec, subjects[k], static_cast<int>(k));
    write_phantom_outputs(series, spec.acquisition, o.format, out / subjects[k].id, !o.no_meshes,
                          o.all_meshes, o.mesh_edge);
    std::cout << subjects[k].id << " (" << subjects[k].sex << ", " << subjects[k].age_years
              << " y): EDV " << subjects[k].edv_ml << " mL, ESV " << subjects[k].esv_ml << " mL\n";
  }
}

}  // namespace

void add_phantom_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "phantom", "Generate a phantom series: contours, exact truth and reference meshes");
  auto o = std::make_shared<PhantomOptions>();
  cmd->option_defaults()->always_capture_default();  // --help shows each default
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--spec", o->spec_file,
                  "Phantom spec JSON file (family, shape_params, motion, acquisition, noise, "
                  "seed); flags below override it");
  cmd->add_option("--shape", o->family,
                  "Shape family: ellipsoid, truncated-ellipsoid, crescent-rv, rv-outflow, mesh");
  cmd->add_option("--params", o->params, "Shape parameters as JSON text or @file");
  cmd->add_option("--cohort", o->cohort,
                  "Generate a cohort instead of one subject: 'paper' (Table I, 10 subjects)");
  cmd->add_option("--seed", o->seed, "Random seed");
  cmd->add_option("--frames", o->frames, "Frames per cardiac cycle");
  cmd->add_option("--slice-thickness", o->thickness, "Slice thickness (mm)");
  cmd->add_option("--gap", o->gap, "Gap between slices (mm)");
  cmd->add_option("--pixel", o->pixel, "PixelSpacing: row spacing, column spacing (mm)")
      ->expected(2);
  cmd->add_option("--mode", o->mode, "Contours: exact or rasterised");
  cmd->add_option("--format", o->format,
                  "Contours as json (contours.json), nifti (labels.nii.gz: a label map, label 1, "
                  "of the truth shapes over each slice's slab; no observer noise) or rtstruct "
                  "(rtstruct.dcm, one ROI named RV, read with --roi RV=RV, and the images/ it "
                  "references)");
  cmd->add_option("--edv", o->edv, "Target end-diastolic volume (mL); 0 keeps the shape's own");
  cmd->add_option("--esv", o->esv, "Target end-systolic volume (mL); 0 = 45 % of EDV");
  cmd->add_option("--noise-radial-mm", o->radial,
                  "Observer noise: SD of smooth radial displacement (mm)");
  cmd->add_option("--noise-shift-mm", o->shift,
                  "Observer noise: SD of per-slice in-plane shift (mm)");
  cmd->add_option("--basal-drop", o->basal,
                  "Observer noise: probability per frame of leaving out the basal slice");
  cmd->add_option("--mesh-edge", o->mesh_edge, "Reference mesh grid spacing (mm)");
  cmd->add_flag("--no-meshes", o->no_meshes, "Do not write reference meshes");
  cmd->add_flag("--all-meshes", o->all_meshes,
                "Write a reference mesh for every frame (default: ED and ES)");
  cmd->callback([o, cmd] { run_phantom(*o, *cmd); });
}

}  // namespace rvbench::cli
