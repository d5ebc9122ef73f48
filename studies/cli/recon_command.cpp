// rvbench recon: the whole method on any supported contour input.
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>
#include <map>
#include <set>

#include "commands.h"
#include "metrics/core/atomic_file.h"
#include "metrics/core/errors.h"
#include "metrics/mesh_io.h"
#include "recon/contours/contour_io.h"
#include "recon/baselines/disc_summation.h"
#include "recon/reconstruct.h"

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

std::vector<int> parse_frames(const std::string& spec, const recon::ContourSet& set) {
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
        for (int f = std::stoi(item.substr(0, dash)); f <= std::stoi(item.substr(dash + 1)); ++f) out.push_back(f);
      }
    } catch (const std::exception&) {
      throw InvalidInputError("--frames: '" + item + "' is not a frame number or range");
    }
  }
  for (int f : out) set.frame(f);  // throws for an unknown frame
  return out;
}

}  // namespace

void add_recon_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("recon", "Reconstruct every frame of a contour input (rvbench JSON or biv-me folder)");
  struct Options {
    std::string input, out, frames, format = "vtp", params, stage = "mesh", backend;
    int jobs = 1;
    double alpha = -1;
    bool no_smooth = false, no_remesh = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("input", o->input, "Contour JSON file or biv-me folder")->required();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--frames", o->frames, "Frames to reconstruct, e.g. 0,5,10-12 (default: all)");
  cmd->add_option("--format", o->format, "Mesh format: vtp, stl, ply, obj or off");
  cmd->add_option("--params", o->params, "Reconstruction parameters as JSON text or @file (see README)");
  cmd->add_option("--stage", o->stage, "Stop after a stage: points (dense point sets as .vtp) or mesh (default)");
  cmd->add_option("--alpha", o->alpha, "Area regularisation alpha (mm)");
  cmd->add_option("--backend", o->backend, "Delaunay backend: tetgen or cgal");
  cmd->add_option("--jobs,-j", o->jobs, "Frames reconstructed in parallel");
  cmd->add_flag("--no-smooth", o->no_smooth, "Skip HC smoothing");
  cmd->add_flag("--no-remesh", o->no_remesh, "Skip remeshing");
  cmd->callback([o] {
    recon::ReconParams params;
    if (!o->params.empty()) {
      std::string text = o->params;
      if (text[0] == '@') text = read_text_file(text.substr(1));
      json j;
      try {
        j = json::parse(text);
      } catch (const json::exception& e) {
        throw InvalidInputError(std::string("--params is not valid JSON: ") + e.what());
      }
      params = recon::recon_params_from_json(j, "--params");
    }
    if (o->alpha >= 0) params.cut.alpha_mm = o->alpha;
    if (!o->backend.empty()) params.cut.backend = recon::delaunay_backend_from_string(o->backend);
    if (o->no_smooth) params.smooth = false;
    if (o->no_remesh) params.remesh.enabled = false;
    if (o->jobs < 1) throw InvalidInputError("--jobs must be >= 1");
    if (o->stage != "mesh" && o->stage != "points") throw InvalidInputError("--stage must be points or mesh");
    const MeshFormat format = mesh_format_from_string(o->format);
    const recon::ContourSet set = recon::read_contours(o->input);
    const std::vector<int> frames = parse_frames(o->frames, set);
    const fs::path out = o->out;

    if (o->stage == "points") {
      for (int f : frames) {
        for (const auto& ps : recon::frame_point_sets(set, f, params)) {
          char name[96];
          std::snprintf(name, sizeof name, "points_frame_%03d_%s.vtp", f, ps.group.c_str());
          write_point_cloud_vtp(out / name, ps.to_cloud());
          std::cout << name << ": " << ps.points.size() << " points, " << ps.planes.size() << " constraint planes\n";
        }
      }
      return;
    }

    std::vector<FrameOutcome> outcomes(frames.size());
    std::atomic<std::size_t> next{0}, done{0};
    std::mutex io;
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    auto worker = [&] {
      for (std::size_t k = next++; k < frames.size(); k = next++) {
        auto& oc = outcomes[k];
        oc.frame = frames[k];
        try {
          oc.result = recon::reconstruct_frame(set, frames[k], params);
          char name[64];
          std::snprintf(name, sizeof name, "frame_%03d", frames[k]);
          write_mesh(out / (std::string(name) + extension_of(format)), oc.result.mesh, format);
          oc.ok = true;
        } catch (const InvalidInputError& e) {
          oc.error = e.what();
          oc.invalid_input = true;
        } catch (const std::exception& e) {
          oc.error = e.what();
        }
        const std::size_t n = ++done;
        std::lock_guard<std::mutex> lock(io);
        for (const auto& w : oc.result.warnings) std::cerr << (tty ? "\r" : "") << "warning: " << w << "\n";
        if (tty) {
          std::cerr << "\r[" << std::string(n * 30 / frames.size(), '#') << std::string(30 - n * 30 / frames.size(), ' ')
                    << "] " << n << "/" << frames.size() << std::flush;
        } else {
          std::cerr << "frame " << oc.frame << ": " << (oc.ok ? "ok" : "FAILED: " + oc.error) << "\n";
        }
      }
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < std::min<int>(o->jobs, static_cast<int>(frames.size())); ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (tty) std::cerr << "\n";

    // An incompletely contoured frame (recon::incomplete_frames) is not
    // comparable with its neighbours: it is reported, not used for ED/ES.
    const std::vector<int> lacking = recon::incomplete_frames(set, params.disc_structures);
    auto lacks_neighbours_slices = [&](int frame) {
      return std::find(lacking.begin(), lacking.end(), frame) != lacking.end();
    };
    json summary = {{"input", o->input}, {"parameters", recon::to_json(params)}, {"frames", json::array()}};
    std::ostringstream csv;
    csv << "frame,status,volume_ml,area_mm2,vertices,triangles,valid,disc_volume_ml,contoured_slices,complete,total_ms,"
           "stack_ms,points_ms,delaunay_ms,graph_ms,maxflow_ms,extract_ms,smooth_ms,remesh_ms,validity_ms,error\n";
    int ed = -1, es = -1;
    double edv = -1, esv = 1e300;
    std::vector<int> incomplete;
    for (const auto& oc : outcomes) {
      json jf = {{"frame", oc.frame}, {"status", oc.ok ? "ok" : "failed"}};
      if (!oc.ok) {
        jf["error"] = oc.error;
        jf["error_kind"] = oc.invalid_input ? "invalid input" : "algorithm";
        std::string err = oc.error;
        std::replace(err.begin(), err.end(), '"', '\'');
        csv << oc.frame << ",failed,,,,,,,,,,,,,,,,,,,\"" << err << "\"\n";
      } else {
        const auto& r = oc.result;
        const bool complete = !lacks_neighbours_slices(oc.frame);
        if (!complete) incomplete.push_back(oc.frame);
        jf.update({{"volume_ml", r.volume_ml}, {"area_mm2", r.area_mm2}, {"vertices", r.mesh.vertices.size()},
                   {"triangles", r.mesh.triangles.size()}, {"valid", r.validity.valid()},
                   {"disc_volume_ml", r.disc_volume_ml}, {"contoured_slices", r.contoured_slices},
                   {"complete", complete}, {"timings", r.timings.to_json()}, {"warnings", r.warnings}});
        json groups = json::array();
        for (const auto& g : r.groups)
          groups.push_back({{"name", g.name}, {"layers", g.layers}, {"points", g.points}, {"tetrahedra", g.tetrahedra},
                            {"repaired_tets", g.repaired_tets}, {"repair_filled_held", g.repair_filled_held},
                            {"dropped_inside_ml", g.dropped_inside_ml},
                            {"tunnel_tets", g.tunnel_tets},
                            {"tunnel_fill_undone", g.tunnel_fill_undone}, {"tunnel_growth", g.tunnel_growth},
                            {"handle_cut_tets", g.handle_cut_tets},
                            {"cut_planes", g.cut_planes}, {"plane_cut_gaps", g.plane_cut_gaps},
                            {"volume_cut_ml", g.volume_cut_ml},
                            {"volume_smoothed_ml", g.volume_smoothed_ml}, {"volume_ml", g.volume_ml},
                            {"smoothing_iterations", g.smoothing_iterations},
                            {"smoothing_frozen_vertices", g.smoothing_frozen_vertices}, {"remeshed", g.remeshed},
                            {"remesh_kept_faces", g.remesh_kept_faces},
                            {"remesh_refined_kept", g.remesh_refined_kept},
                            {"remesh_unrefined_kept_faces", g.remesh_unrefined_kept_faces},
                            {"low_angle_before", g.low_angle_before}, {"low_angle_after", g.low_angle_after},
                            {"low_angle_tips_excised", g.low_angle_tips_excised},
                            {"low_angle_spikes_removed", g.low_angle_spikes_removed}});
        jf["groups"] = groups;
        const auto& t = r.timings;
        csv << std::setprecision(10) << oc.frame << ",ok," << r.volume_ml << "," << r.area_mm2 << "," << r.mesh.vertices.size()
            << "," << r.mesh.triangles.size() << "," << (r.validity.valid() ? 1 : 0) << "," << r.disc_volume_ml << ","
            << r.contoured_slices << "," << (complete ? 1 : 0) << "," << t.total_ms << "," << t.stack_ms << ","
            << t.points_ms << "," << t.delaunay_ms << "," << t.graph_ms << "," << t.maxflow_ms << "," << t.extract_ms
            << "," << t.smooth_ms << "," << t.remesh_ms << "," << t.validity_ms << ",\n";
        if (complete && r.volume_ml > edv) {
          edv = r.volume_ml;
          ed = oc.frame;
        }
        if (complete && r.volume_ml < esv) {
          esv = r.volume_ml;
          es = oc.frame;
        }
      }
      summary["frames"].push_back(jf);
    }
    summary["ed_frame"] = ed;
    summary["es_frame"] = es;
    summary["incomplete_frames"] = incomplete;
    write_file_atomically(out / "summary.json", summary.dump(1) + "\n");
    write_file_atomically(out / "summary.csv", csv.str());
    int failed = 0, invalid = 0;
    for (const auto& oc : outcomes) {
      failed += oc.ok ? 0 : 1;
      invalid += oc.invalid_input ? 1 : 0;
    }
    std::cout << std::fixed << std::setprecision(1);
    for (const auto& oc : outcomes)
      if (oc.ok)
        std::cout << "frame " << std::setw(3) << oc.frame << ": " << std::setw(7) << oc.result.volume_ml << " mL  (disc "
                  << oc.result.disc_volume_ml << " mL, " << oc.result.contoured_slices << " slices, "
                  << std::setprecision(0) << oc.result.timings.total_ms << std::setprecision(1) << " ms)\n";
      else
        std::cout << "frame " << std::setw(3) << oc.frame << ": FAILED: " << oc.error << "\n";
    if (!incomplete.empty()) {
      std::cout << "note: incompletely contoured frames (a slice both neighbouring frames have is missing inside the stack, or two beyond one end; not comparable, not used for ED/ES):";
      for (int f : incomplete) std::cout << " " << f;
      std::cout << "\n";
    }
    if (ed >= 0 && es >= 0) {
      std::cout << "ED frame " << ed << " (" << edv << " mL), ES frame " << es << " (" << esv << " mL), stroke volume "
                << edv - esv << " mL, ejection fraction " << 100 * (edv - esv) / edv << " %\n";
    }
    if (invalid > 0)
      throw InvalidInputError(std::to_string(failed) + " of " + std::to_string(outcomes.size()) +
                              " frames failed, " + std::to_string(invalid) + " on their input (see summary.json)");
    if (failed > 0) throw AlgorithmError(std::to_string(failed) + " of " + std::to_string(outcomes.size()) + " frames failed (see summary.json)");
  });
}

}  // namespace rvbench::cli
