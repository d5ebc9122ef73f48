// rvbench recon: the whole method on any supported contour input.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "commands.h"
#include "metrics/mesh_io.h"
#include "recon/baselines/disc_summation.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/parallel_for.h"

namespace rvbench::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct FrameOutcome {
  int frame = 0;
  bool ok = false;
  bool invalid_input = false;  ///< Failed on the input (exit 2) rather than in the method (exit 4).
  std::string error;
  recon::FrameReconstruction result;
};

std::vector<int> parse_frames(const std::string& spec, const ContourSet& set) {
  std::vector<int> all;
  for (const auto& f : set.frames) all.push_back(f.index);
  if (spec.empty()) return all;
  std::vector<int> out;
  std::stringstream ss(spec);
  for (std::string item; std::getline(ss, item, ',');) {
    const auto dash = item.find('-');
    try {
      if (dash == std::string::npos) {
        out.push_back(std::stoi(item));
      } else {
        for (int f = std::stoi(item.substr(0, dash)); f <= std::stoi(item.substr(dash + 1)); ++f)
          out.push_back(f);
      }
    } catch (const std::exception&) {
      throw InvalidInputError("--frames: '" + item + "' is not a frame number or range");
    }
  }
  for (int f : out) set.frame(f);  // throws for an unknown frame
  return out;
}

struct Options {
  std::string input, out, frames, format = "vtp", params, stage = "mesh", backend, labels, rois,
                                  images;
  int jobs = 1;
  double alpha = -1;
  bool no_smooth = false, no_remesh = false;
};

recon::ReconParams params_from(const Options& o) {
  recon::ReconParams params;
  if (!o.params.empty()) {
    std::string text = o.params;
    if (text[0] == '@') text = read_text_file(text.substr(1));
    // A bare word is a preset's name (paper, volume-restore).
    if (std::isalpha(static_cast<unsigned char>(text[0])) &&
        text.find_first_of("{}[]\":") == std::string::npos)
      text = json(text).dump();
    json j;
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {
      throw InvalidInputError(std::string("--params is not valid JSON: ") + e.what());
    }
    params = recon::recon_params_from_json(j, "--params");
  }
  if (o.alpha >= 0) params.cut.alpha_mm = o.alpha;
  if (!o.backend.empty()) params.cut.backend = recon::delaunay_backend_from_string(o.backend);
  if (o.no_smooth) params.smoothing.enabled = false;
  if (o.no_remesh) params.remesh.enabled = false;
  return params;
}

// --stage registration: the breath-hold shifts of every frame's short-axis
// slices against its long-axis contours, as registration.json and a table.
void write_registration(const ContourSet& set, const std::vector<int>& frames,
                        const recon::ReconParams& params, const fs::path& out) {
  nlohmann::json j = nlohmann::json::array();
  for (int f : frames) {
    const auto r = recon::frame_registration(set, f, params);
    for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
    std::cout << "frame " << f << ": " << r.lax_slices
              << " long-axis slices; shift of each short-axis slice along its image row (X) and "
                 "column (Y) directions\n";
    int large = 0;
    for (const auto& s : r.slices) {
      // Beyond kLargeShiftMm the shift is flagged: a slice moved that far is
      // more often a contour or registration problem than a breath-hold.
      constexpr double kLargeShiftMm = 5.0;
      const bool is_large = s.estimated && s.shift_mm.norm() > kLargeShiftMm;
      large += is_large ? 1 : 0;
      char line[320];
      std::snprintf(line, sizeof line,
                    "  %-12s X %+6.2f  Y %+6.2f mm  crossings %3d  rms %5.2f -> %5.2f mm  %s%s\n",
                    s.slice_id.c_str(), s.shift_mm.x(), s.shift_mm.y(), s.crossings,
                    s.rms_before_mm, s.rms_after_mm, s.estimated ? "" : s.note.c_str(),
                    is_large ? "LARGE: over 5 mm, check this slice's contours and crossings" : "");
      std::cout << line;
    }
    if (large > 0)
      std::cout << "  " << large << " slice" << (large == 1 ? "" : "s")
                << " moved over 5 mm: check them before applying the shifts\n";
    nlohmann::json jf = r;
    jf["frame"] = f;
    j.push_back(jf);
  }
  write_file_atomically(out / "registration.json", j.dump(1) + "\n");
  std::cout << "shifts written to " << (out / "registration.json").string()
            << "; to reconstruct with them applied: --params "
               "'{\"points\": {\"breath_hold_correction\": true}}' (recon/docs/long-axis.md)\n";
}

// --stage points: the dense point sets as .vtp, one per frame and group.
void write_point_sets(const ContourSet& set, const std::vector<int>& frames,
                      const recon::ReconParams& params, const fs::path& out) {
  for (int f : frames) {
    for (const auto& ps : recon::frame_point_clouds(set, f, params)) {
      char name[96];
      std::snprintf(name, sizeof name, "points_frame_%03d_%s.vtp", f, ps.group.c_str());
      write_point_cloud_vtp(out / name, ps.cloud);
      std::cout << name << ": " << ps.cloud.points.size() << " points, " << ps.constraint_planes
                << " constraint planes\n";
    }
  }
}

// frame_NNN.<extension>: the name of a frame's mesh in the output folder.
std::string mesh_file_name(int frame, MeshFormat format) {
  char name[64];
  std::snprintf(name, sizeof name, "frame_%03d", frame);
  return name + extension_of(format);
}

// Every frame, `jobs` at a time, each mesh written as soon as it is made.
std::vector<FrameOutcome> reconstruct_frames(const ContourSet& set, const std::vector<int>& frames,
                                             const recon::ReconParams& params, const fs::path& out,
                                             MeshFormat format, int jobs) {
  std::vector<FrameOutcome> outcomes(frames.size());
  std::atomic<std::size_t> done{0};
  std::mutex io;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  studies::parallel_for(frames.size(), jobs, [&](std::size_t k) {
    auto& oc = outcomes[k];
    oc.frame = frames[k];
    try {
      oc.result = recon::reconstruct_frame(set, frames[k], params);
      write_mesh(out / mesh_file_name(frames[k], format), oc.result.mesh, format);
      oc.ok = true;
    } catch (const InvalidInputError& e) {
      oc.error = e.what();
      oc.invalid_input = true;
    } catch (const std::exception& e) {
      oc.error = e.what();
    }
    const std::size_t n = ++done;
    std::lock_guard<std::mutex> lock(io);
    // Warnings and a failure's message go to stderr, once; the summary on
    // stdout lists the volumes.
    for (const auto& w : oc.result.warnings)
      std::cerr << (tty ? "\r" : "") << "warning: " << w << "\n";
    if (!oc.ok)
      std::cerr << (tty ? "\r" : "") << "frame " << oc.frame << ": FAILED: " << oc.error << "\n";
    if (tty) {
      std::cerr << "\r[" << std::string(n * 30 / frames.size(), '#')
                << std::string(30 - n * 30 / frames.size(), ' ') << "] " << n << "/"
                << frames.size() << std::flush;
    } else if (oc.ok) {
      std::cerr << "frame " << oc.frame << ": ok\n";
    }
  });
  if (tty) std::cerr << "\n";
  return outcomes;
}

// Meshes of an earlier run in the output folder (frame_NNN.<mesh format>)
// that this run did not write: a frame it did not reconstruct, or one that
// failed now, or another format. Left beside the new ones they would read as
// this run's results; summary.json lists only this run's frames.
void remove_stale_meshes(const fs::path& out, const std::vector<FrameOutcome>& outcomes,
                         MeshFormat format) {
  static const std::regex frame_name(R"(^frame_[0-9]{3,}(\.[A-Za-z]+)$)");
  auto is_mesh_extension = [](const std::string& ext) {
    try {
      mesh_format_from_string(ext);
      return true;
    } catch (const InvalidInputError&) {
      return false;
    }
  };
  std::set<std::string> written;
  for (const auto& oc : outcomes)
    if (oc.ok) written.insert(mesh_file_name(oc.frame, format));
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out, ec)) {
    const std::string name = entry.path().filename().string();
    std::smatch m;
    if (!entry.is_regular_file() || !std::regex_match(name, m, frame_name) ||
        !is_mesh_extension(m[1].str()) || written.count(name))
      continue;
    if (fs::remove(entry.path(), ec)) removed.push_back(name);
  }
  if (removed.empty()) return;
  std::sort(removed.begin(), removed.end());
  std::cerr << "note: removed " << removed.size() << " mesh file"
            << (removed.size() == 1 ? "" : "s") << " of an earlier run from " << out.string()
            << " (" << removed.front() << (removed.size() > 1 ? " ... " + removed.back() : "")
            << ")\n";
}

// ED and ES among the complete frames: the largest and smallest volume.
struct Phases {
  int ed = -1, es = -1;
  double edv = -1, esv = 1e300;
  std::vector<int> incomplete;
};

// summary.json and summary.csv; returns the phases found.
Phases write_summaries(const Options& o, const ContourSet& set, const recon::ReconParams& params,
                       const std::vector<FrameOutcome>& outcomes) {
  // An incompletely contoured frame (recon::incomplete_frames) is not
  // comparable with its neighbours: it is reported, not used for ED/ES.
  const std::vector<int> lacking = recon::incomplete_frames(set, params.disc_structures);
  // Every field is described in recon/docs/summary.md (tests/cli/first_hour.sh checks it).
  json summary = {{"rvbench", {{"version", version()}, {"commit", git_commit()}}},
                  {"input", o.input},
                  {"parameters", recon::to_json(params)},
                  {"frames", json::array()}};
  std::ostringstream csv;
  csv << "frame,status,volume_ml,area_mm2,vertices,triangles,valid,disc_volume_ml,contoured_slices,"
         "complete,total_ms,"
         "stack_ms,points_ms,delaunay_ms,graph_ms,maxflow_ms,extract_ms,smooth_ms,remesh_ms,"
         "restore_ms,validity_ms,error\n";
  Phases ph;
  for (const auto& oc : outcomes) {
    if (!oc.ok) {
      summary["frames"].push_back(
          {{"frame", oc.frame},
           {"status", "failed"},
           {"error", oc.error},
           {"error_kind", oc.invalid_input ? "invalid input" : "algorithm"}});
      std::string err = oc.error;
      std::replace(err.begin(), err.end(), '"', '\'');
      csv << oc.frame << ",failed,,,,,,,,,,,,,,,,,,,,\"" << err << "\"\n";
      continue;
    }
    const auto& r = oc.result;
    const bool complete = std::find(lacking.begin(), lacking.end(), oc.frame) == lacking.end();
    if (!complete) ph.incomplete.push_back(oc.frame);
    json jf = r;
    jf["status"] = "ok";
    jf["complete"] = complete;
    summary["frames"].push_back(jf);
    const auto& t = r.timings;
    csv << std::setprecision(10) << oc.frame << ",ok," << r.volume_ml << "," << r.area_mm2 << ","
        << r.mesh.vertices.size() << "," << r.mesh.triangles.size() << ","
        << (r.validity.valid() ? 1 : 0) << "," << r.disc_volume_ml << "," << r.contoured_slices
        << "," << (complete ? 1 : 0) << "," << t.total_ms << "," << t.stack_ms << "," << t.points_ms
        << "," << t.delaunay_ms << "," << t.graph_ms << "," << t.maxflow_ms << "," << t.extract_ms
        << "," << t.smooth_ms << "," << t.remesh_ms << "," << t.restore_ms << "," << t.validity_ms
        << ",\n";
    if (complete && r.volume_ml > ph.edv) ph.edv = r.volume_ml, ph.ed = oc.frame;
    if (complete && r.volume_ml < ph.esv) ph.esv = r.volume_ml, ph.es = oc.frame;
  }
  // One complete frame is no ED/ES pair: es_frame -1.
  summary["ed_frame"] = ph.ed;
  summary["es_frame"] = ph.es == ph.ed ? -1 : ph.es;
  summary["incomplete_frames"] = ph.incomplete;
  const fs::path out = o.out;
  write_file_atomically(out / "summary.json", summary.dump(1) + "\n");
  write_file_atomically(out / "summary.csv", csv.str());
  return ph;
}

void print_summary(const std::vector<FrameOutcome>& outcomes, const Phases& ph) {
  std::cout << std::fixed << std::setprecision(1);
  for (const auto& oc : outcomes)
    if (oc.ok)
      std::cout << "frame " << std::setw(3) << oc.frame << ": " << std::setw(7)
                << oc.result.volume_ml << " mL  (disc " << oc.result.disc_volume_ml << " mL, "
                << oc.result.contoured_slices << " slices, " << std::setprecision(0)
                << oc.result.timings.total_ms << std::setprecision(1) << " ms)\n";
    else
      std::cout << "frame " << std::setw(3) << oc.frame
                << ": failed (its message is on stderr and in summary.json)\n";
  if (!ph.incomplete.empty()) {
    std::cout << "note: incompletely contoured frames (a slice both neighbouring frames have is "
                 "missing inside the "
                 "stack, or two beyond one end; not comparable, not used for ED/ES):";
    for (int f : ph.incomplete) std::cout << " " << f;
    std::cout << "\n";
  }
  if (ph.ed >= 0 && ph.ed == ph.es) {
    std::cout << "one complete frame: no ED/ES pair, so no stroke volume or ejection fraction\n";
  } else if (ph.ed >= 0 && ph.es >= 0) {
    std::cout << "ED frame " << ph.ed << " (" << ph.edv << " mL), ES frame " << ph.es << " ("
              << ph.esv << " mL), stroke volume " << ph.edv - ph.esv << " mL, ejection fraction "
              << 100 * (ph.edv - ph.esv) / ph.edv << " %\n";
  }
}

// Exit 2 when a frame failed on its input, else 4 when one failed in the method.
void throw_on_failures(const std::vector<FrameOutcome>& outcomes) {
  int failed = 0, invalid = 0;
  for (const auto& oc : outcomes) {
    failed += oc.ok ? 0 : 1;
    invalid += oc.invalid_input ? 1 : 0;
  }
  const std::string of =
      std::to_string(failed) + " of " + std::to_string(outcomes.size()) + " frames failed";
  if (invalid > 0)
    throw InvalidInputError(of + ", " + std::to_string(invalid) +
                            " on their input (see summary.json)");
  if (failed > 0) throw AlgorithmError(of + " (see summary.json)");
}

}  // namespace

void add_recon_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "recon",
      "Reconstruct every frame of a contour input (rvbench JSON, biv-me folder, NIfTI label map, "
      "DICOM RTSTRUCT)");
  auto o = std::make_shared<Options>();
  cmd->add_option("input", o->input,
                  "Contour JSON file, biv-me folder, NIfTI label map (.nii, .nii.gz) or DICOM RT "
                  "structure set (.dcm)")
      ->required();
  cmd->add_option("--labels", o->labels,
                  "Label map: which labels are which structure: acdc, mnms, or e.g. RV=1,LV=3 "
                  "(recon/docs/label-maps.md)");
  cmd->add_option("--roi", o->rois,
                  "RT structure set: which ROI is which structure, e.g. RV=\"RV endo\" "
                  "(recon/docs/rtstruct.md)");
  cmd->add_option("--images", o->images,
                  "RT structure set: the folder of the images it references (geometry, frames)");
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--frames", o->frames, "Frames to reconstruct, e.g. 0,5,10-12 (default: all)");
  cmd->add_option("--format", o->format, "Mesh format: vtp, stl, ply, obj or off");
  cmd->add_option("--params", o->params,
                  "Reconstruction parameters as JSON text or @file, or a preset's name: paper "
                  "(the published method), volume-restore (recon/docs/parameters.md)");
  cmd->add_option("--stage", o->stage,
                  "Stop after a stage: registration (breath-hold shifts of the short-axis slices "
                  "against the long-axis contours, registration.json), points (dense point sets "
                  "as .vtp) or mesh (default)");
  cmd->add_option("--alpha", o->alpha, "Area regularisation alpha (mm)");
  cmd->add_option("--backend", o->backend, "Delaunay backend: tetgen or cgal");
  cmd->add_option("--jobs,-j", o->jobs, "Frames reconstructed in parallel");
  cmd->add_flag("--no-smooth", o->no_smooth, "Skip HC smoothing");
  cmd->add_flag("--no-remesh", o->no_remesh, "Skip remeshing");
  cmd->callback([o] {
    const recon::ReconParams params = params_from(*o);
    if (o->jobs < 1) throw InvalidInputError("--jobs must be >= 1");
    if (o->stage != "mesh" && o->stage != "points" && o->stage != "registration")
      throw InvalidInputError("--stage must be registration, points or mesh");
    const MeshFormat format = mesh_format_from_string(o->format);
    recon::InputOptions input_options;
    input_options.labels = o->labels;
    input_options.rois = o->rois;
    input_options.images = o->images;
    const ContourSet set = recon::read_contours(o->input, input_options);
    const std::vector<int> frames = parse_frames(o->frames, set);
    if (o->stage == "registration") {
      fs::create_directories(o->out);
      write_registration(set, frames, params, o->out);
      return;
    }
    if (o->stage == "points") {
      write_point_sets(set, frames, params, o->out);
      return;
    }
    const auto outcomes = reconstruct_frames(set, frames, params, o->out, format, o->jobs);
    remove_stale_meshes(o->out, outcomes, format);
    const Phases phases = write_summaries(*o, set, params, outcomes);
    print_summary(outcomes, phases);
    throw_on_failures(outcomes);
  });
}

void add_convert_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "convert",
      "Write any contour input (biv-me folder, NIfTI label map, RT structure set, JSON) as "
      "rvbench contour JSON");
  auto input = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto labels = std::make_shared<std::string>();
  auto rois = std::make_shared<std::string>();
  auto images = std::make_shared<std::string>();
  auto frames = std::make_shared<std::string>();
  cmd->add_option("input", *input,
                  "Contour JSON file, biv-me folder, NIfTI label map (.nii, .nii.gz) or DICOM RT "
                  "structure set (.dcm)")
      ->required();
  cmd->add_option("--out", *out, "The contour JSON file to write")->required();
  cmd->add_option("--labels", *labels,
                  "Label map: which labels are which structure: acdc, mnms, or e.g. RV=1,LV=3");
  cmd->add_option("--roi", *rois, "RT structure set: which ROI is which structure");
  cmd->add_option("--images", *images, "RT structure set: the folder of its images");
  cmd->add_option("--frames", *frames,
                  "Frames to keep, e.g. 0,5,10-12 (default: all), for example a small test file");
  cmd->callback([input, out, labels, rois, images, frames] {
    recon::InputOptions options;
    options.labels = *labels;
    options.rois = *rois;
    options.images = *images;
    ContourSet set = recon::read_contours(*input, options);
    const std::vector<int> keep = parse_frames(*frames, set);
    std::erase_if(set.frames, [&](const Frame& f) {
      return std::find(keep.begin(), keep.end(), f.index) == keep.end();
    });
    recon::write_contours_json(*out, set);
    std::size_t contours = 0;
    for (const auto& f : set.frames)
      for (const auto& s : f.slices) contours += s.contours.size();
    std::cout << *input << ": " << set.frames.size() << " frames, " << contours << " contours -> "
              << *out << "\n";
    if (auto n = set.metadata.find("reader_notes"); n != set.metadata.end())
      std::cout << "notes: " << n->second << "\n";
  });
}

}  // namespace rvbench::cli
