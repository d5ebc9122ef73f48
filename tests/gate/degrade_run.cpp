// A copy of a study run folder, degraded in one way just past one of the
// gate's rules (tests/gate/run_gate.sh checks that the gate fails on it):
//   bias        the graph-cut volumes of one configuration 0.5 % lower
//               (its truth errors follow): a -0.5 % bias
//   lost        one graph-cut case of one configuration failed
//   offset      every saved surface moved 0.05 mm along its vertex normals
//   nonmanifold one saved surface with its first triangle twice (three
//               triangles on each of its edges)
// usage: gate_degrade KIND RUN_DIR OUT_DIR
#include <Eigen/Geometry>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "metrics/mesh_io.h"
#include "rvbench/atomic_file.h"
#include "studies/case_result.h"

namespace fs = std::filesystem;
using nlohmann::json;
using rvbench::studies::CaseResult;

namespace {

// Applies `edit` to the ok graph-cut cases of the first configuration
// (subject/variant) that has one: all its frames, or only the first with
// `first_only`. Returns whether any case was edited.
template <class Edit>
bool edit_graph_cut_cases(const fs::path& run, bool first_only, Edit edit) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(run / "cases"))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::string config;
  for (const auto& f : files) {
    json j = json::parse(rvbench::read_text_file(f));
    bool edited = false;
    for (auto& jc : j.at("cases")) {
      auto c = jc.get<CaseResult>();
      if (c.method != "graph-cut" || !c.ok()) continue;
      if (config.empty()) config = c.subject + "/" + c.variant;
      if (c.subject + "/" + c.variant != config) continue;
      edit(c);
      jc = c;
      edited = true;
    }
    if (!edited) continue;
    rvbench::write_file_atomically(f, j.dump(1) + "\n");
    if (first_only) break;
  }
  return !config.empty();
}

std::vector<fs::path> saved_meshes(const fs::path& run) {
  std::vector<fs::path> out;
  if (fs::is_directory(run / "meshes"))
    for (const auto& e : fs::directory_iterator(run / "meshes")) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Moves every vertex `d` mm along its area-weighted normal.
void offset_mesh(rvbench::TriangleMesh& m, double d) {
  std::vector<Eigen::Vector3d> n(m.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[1]] - m.vertices[t[0]];
    const Eigen::Vector3d b = m.vertices[t[2]] - m.vertices[t[0]];
    for (int v : t) n[v] += a.cross(b);
  }
  for (std::size_t v = 0; v < n.size(); ++v)
    if (n[v].norm() > 0) m.vertices[v] += d * n[v].normalized();
}

bool degrade(const std::string& kind, const fs::path& out) {
  if (kind == "bias")
    return edit_graph_cut_cases(out, false, [](CaseResult& c) {
      *c.volume_ml *= 0.995;
      if (c.truth) {
        c.truth->error_ml = *c.volume_ml - c.truth->truth_ml;
        c.truth->error_percent = 100.0 * c.truth->error_ml / c.truth->truth_ml;
      }
    });
  if (kind == "lost")
    return edit_graph_cut_cases(out, true, [](CaseResult& c) {
      c.status = rvbench::studies::CaseStatus::Failed;
      c.error = "degraded by gate_degrade";
      c.volume_ml.reset();
      c.truth.reset();
      c.surface.reset();
      c.mesh.reset();
    });
  const auto meshes = saved_meshes(out);
  if (meshes.empty()) return false;
  if (kind == "offset") {
    for (const auto& p : meshes) {
      auto m = rvbench::read_mesh(p);
      offset_mesh(m, 0.05);
      rvbench::write_mesh(p, m);
    }
    return true;
  }
  if (kind == "nonmanifold") {
    auto m = rvbench::read_mesh(meshes.front());
    m.triangles.push_back(m.triangles.front());
    for (auto& [name, values] : m.cell_data) values.push_back(values.front());
    rvbench::write_mesh(meshes.front(), m);
    return true;
  }
  throw std::invalid_argument("unknown kind '" + kind + "' (bias, lost, offset, nonmanifold)");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: gate_degrade bias|lost|offset|nonmanifold RUN_DIR OUT_DIR\n";
    return 2;
  }
  try {
    fs::remove_all(argv[3]);
    fs::copy(argv[2], argv[3], fs::copy_options::recursive);
    if (!degrade(argv[1], argv[3])) {
      std::cerr << "gate_degrade: nothing to degrade in '" << argv[2] << "'\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "gate_degrade: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
