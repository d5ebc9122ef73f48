#include "studies/external_method.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>

#include "metrics/mesh_io.h"
#include "metrics/volume.h"
#include "recon/contours/contour_io.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/process.h"

namespace rvbench::studies {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::vector<std::string> kMeshExtensions = {".vtp", ".stl", ".ply", ".obj", ".off"};

std::string default_output(const ExternalMethodSpec& s) {
  if (!s.output.empty()) return s.output;
  return s.returns == ExternalReturns::Volume ? "volume.json" : "mesh.vtp";
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("rvbench") : p.string();
}

}  // namespace

void validate(const ExternalMethodSpec& s, const std::string& where) {
  if (s.command.empty() || s.command[0].empty())
    throw InvalidInputError(where + ": 'command' must be a non-empty array of strings");
  const fs::path out = default_output(s);
  if (out.has_parent_path() || out.filename() != out || out == "." || out == "..")
    throw InvalidInputError(where + ": 'output' must be a file name in the case folder, not '" +
                            out.string() + "'");
  const std::string ext = out.extension().string();
  if (s.returns == ExternalReturns::Mesh &&
      std::find(kMeshExtensions.begin(), kMeshExtensions.end(), ext) == kMeshExtensions.end())
    throw InvalidInputError(where +
                            ": a mesh output must end in .vtp, .stl, .ply, .obj or .off, not '" +
                            out.string() + "'");
  if (s.returns == ExternalReturns::Volume && ext != ".json")
    throw InvalidInputError(where + ": a volume output must be a .json file, not '" + out.string() +
                            "'");
  if (!std::isfinite(s.timeout_s) || !(s.timeout_s > 0 && s.timeout_s <= 86400))
    throw InvalidInputError(where + ": timeout_s must lie in (0, 86400] s");
}

namespace {

// Writes frame `frame_index` of `contours` into `dir` in the spec's input
// format; returns the path {input} names.
fs::path write_case_input(const ExternalMethodSpec& spec, const ContourSet& contours,
                          int frame_index, const fs::path& dir) {
  ContourSet one;
  one.source = contours.source;
  one.metadata = contours.metadata;
  one.frames.push_back(contours.frame(frame_index));
  if (spec.input_format == ExternalInputFormat::Bivme) {
    recon::write_bivme_folder(dir / "bivme", one);
    return dir / "bivme";
  }
  recon::write_contours_json(dir / "contours.json", one);
  return dir / "contours.json";
}

// The command's arguments with the placeholders replaced; a relative path
// of the study's folder (a script beside the study) made absolute.
std::vector<std::string> case_argv(const ExternalMethodSpec& spec, const fs::path& input,
                                   const fs::path& output, const fs::path& dir, int frame_index) {
  const fs::path study_dir = fs::absolute(spec.study_dir);
  std::vector<std::string> argv;
  std::error_code ec;
  for (const auto& arg : spec.command) {
    std::string a = arg;
    a = replace_all(a, "{input}", input.string());
    a = replace_all(a, "{output}", output.string());
    a = replace_all(a, "{case_dir}", dir.string());
    a = replace_all(a, "{frame}", std::to_string(frame_index));
    a = replace_all(a, "{study_dir}", study_dir.string());
    a = replace_all(a, "{rvbench}", self_executable());
    if (a == arg && !a.empty() && fs::path(a).is_relative() &&
        fs::is_regular_file(study_dir / a, ec))
      a = (study_dir / a).string();
    argv.push_back(a);
  }
  return argv;
}

// The command as the study wrote it, for messages.
std::string shown_command(const ExternalMethodSpec& spec) {
  std::string shown;
  for (const auto& a : spec.command) shown += (shown.empty() ? "" : " ") + a;
  if (shown.size() > 120) shown = shown.substr(0, 117) + "...";
  return "'" + shown + "'";
}

using Fail = std::function<ExternalMethodError(const std::string&, const std::string&)>;

double read_volume_output(const fs::path& output, const Fail& fail) {
  json j;
  try {
    j = json::parse(read_text_file(output));
  } catch (const std::exception& e) {
    throw fail("bad-volume", "'" + output.filename().string() + "' is not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("volume_ml") || !j["volume_ml"].is_number() ||
      !std::isfinite(j["volume_ml"].get<double>()) || !(j["volume_ml"].get<double>() > 0))
    throw fail("bad-volume",
               "'" + output.filename().string() + "' holds no finite positive number 'volume_ml'");
  return j["volume_ml"].get<double>();
}

// The mesh output, closed, manifold and intersection-free, turned outward
// where it was oriented inward (with a warning).
void read_mesh_output(const fs::path& output, const Fail& fail, ExternalResult& r) {
  TriangleMesh mesh;
  try {
    mesh = read_mesh(output);
  } catch (const std::exception& e) {
    throw fail("not-a-mesh",
               "'" + output.filename().string() + "' is not a readable mesh (" + e.what() + ")");
  }
  MeshValidity v = check_validity(mesh);
  if (!v.closed() || !v.manifold())
    throw fail("open-mesh", "'" + output.filename().string() + "' is not a closed 2-manifold (" +
                                v.summary() + ")");
  if (v.self_intersecting_pairs > 0)
    throw fail("self-intersecting",
               "'" + output.filename().string() + "' intersects itself (" + v.summary() + ")");
  bool flipped = false;
  if (v.oriented()) r.volume_ml = orient_outward(mesh, &flipped);
  if (flipped) {
    r.warnings.push_back("external method: the mesh was oriented inward; turned outward");
    v = check_validity(mesh);  // per-component orientation changed
  } else if (!v.oriented()) {
    r.volume_ml = mesh_volume_ml(mesh);
  }
  r.validity = v;
  r.mesh = std::move(mesh);
}

}  // namespace

ExternalResult run_external_method(const ExternalMethodSpec& spec, const ContourSet& contours,
                                   int frame_index, const fs::path& case_dir) {
  validate(spec, "external method");
  std::error_code ec;
  fs::remove_all(case_dir, ec);  // nothing of an earlier attempt may pass for output
  fs::create_directories(case_dir, ec);
  if (ec) throw IoError("cannot create '" + case_dir.string() + "': " + ec.message());
  const fs::path dir = fs::absolute(case_dir);
  const fs::path input = write_case_input(spec, contours, frame_index, dir);
  const fs::path output = dir / default_output(spec);
  ProcessParams pp;
  pp.argv = case_argv(spec, input, output, dir, frame_index);
  pp.working_dir = dir;
  pp.env = spec.env;
  pp.timeout_s = spec.timeout_s;
  pp.stdout_file = dir / "stdout.txt";
  pp.stderr_file = dir / "stderr.txt";
  const ProcessResult pr = run_process(pp);
  const std::string tail = file_tail(pp.stderr_file);
  const std::string shown = shown_command(spec);
  const Fail fail = [&](const std::string& reason, const std::string& message) {
    return ExternalMethodError(reason, "external method: " + message, tail, pr.wall_ms);
  };
  if (!pr.started) throw fail("start", pr.start_error);
  if (pr.timed_out) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", spec.timeout_s);
    throw fail("timeout", shown + " did not finish within " + limit +
                              " s and was killed with its process group");
  }
  if (pr.signal != 0)
    throw fail("signal", shown + " was ended by signal " + std::to_string(pr.signal) + " (" +
                             strsignal(pr.signal) + ")");
  if (pr.exit_code != 0)
    throw fail("exit", shown + " exited with status " + std::to_string(pr.exit_code));
  if (!fs::is_regular_file(output, ec))
    throw fail("no-output", shown + " exited 0 but wrote no '" + output.filename().string() + "'");
  ExternalResult r;
  r.wall_ms = pr.wall_ms;
  if (spec.returns == ExternalReturns::Volume)
    r.volume_ml = read_volume_output(output, fail);
  else
    read_mesh_output(output, fail, r);
  return r;
}

}  // namespace rvbench::studies
