// The gate's comparison of runs with the baseline, its table and its
// update (studies/gate.h).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "metrics/distance.h"
#include "metrics/mesh_io.h"
#include "metrics/validity.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/gate.h"

namespace rvbench::studies {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kBaselineVersion = 2;

const std::set<std::string> kLowerIsBetter = {
    "failed_cases",          "mean_abs_volume_error_percent",
    "mean_distance_mm",      "p95_distance_mm",
    "hausdorff_mm",          "max_genus",
    "base_mean_distance_mm", "mid_mean_distance_mm",
    "apex_mean_distance_mm"};
const std::set<std::string> kHigherIsBetter = {"valid_percent", "share_min_angle_30_percent"};

std::string text(const json& v) {
  if (v.is_null()) return "missing";
  if (v.is_number_float()) {
    std::ostringstream os;
    os << std::setprecision(10) << v.get<double>();
    return os.str();
  }
  return v.dump();
}

bool same_number(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  // Relative, with an absolute floor for values at 0 (a bias of exactly 0).
  return std::abs(a - b) <= kGateRelativeTolerance * std::max(std::abs(a), std::abs(b)) ||
         std::abs(a - b) <= 1e-12;
}

// Equal within the relative tolerance: numbers, or lists of [frame, value].
bool same_value(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) return same_number(a.get<double>(), b.get<double>());
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!same_value(a[i], b[i])) return false;
    return true;
  }
  return a == b;
}

GateDirection direction_of(const std::string& metric, const json& base, const json& now) {
  if (!base.is_number() || !now.is_number()) return GateDirection::Changed;
  const double b = base.get<double>(), n = now.get<double>();
  if (kLowerIsBetter.count(metric)) return n < b ? GateDirection::Better : GateDirection::Worse;
  if (kHigherIsBetter.count(metric)) return n > b ? GateDirection::Better : GateDirection::Worse;
  if (metric == "volume_bias_percent")
    return std::abs(n) < std::abs(b) ? GateDirection::Better : GateDirection::Worse;
  return GateDirection::Changed;
}

const char* direction_name(GateDirection d) {
  switch (d) {
    case GateDirection::Better:
      return "better";
    case GateDirection::Worse:
      return "worse";
    case GateDirection::Changed:
      return "changed";
    case GateDirection::Unchanged:
      break;
  }
  return "unchanged";
}

// One metric of one configuration against its rule.
GateLine compare_metric(const std::string& study, const std::string& configuration,
                        const std::string& metric, const json& base, const json& now,
                        const json& rules) {
  GateLine l{study, configuration, metric, text(base), text(now), "", GateDirection::Unchanged,
             true};
  const json rule = rules.value(metric, json{{"kind", "unchanged"}});
  const std::string kind = rule.value("kind", "unchanged");
  if (kind == "shown") {
    l.rule = "shown, not gated (wall time: the benchmarks gate speed)";
    return l;
  }
  l.rule = "unchanged within 1e-9 relative";
  if (now.is_null()) {
    l.direction = GateDirection::Changed;
    l.passed = false;
    l.rule = "the metric is missing from the run";
    return l;
  }
  if (same_value(base, now)) return l;
  l.direction = direction_of(metric, base, now);
  l.passed = rule.value("may_improve", false) && l.direction == GateDirection::Better;
  return l;
}

// The run's metrics for each study of the baseline, checked to be of that
// study and of the baseline's build configuration.
std::map<std::string, const json*> runs_by_study(const json& baseline,
                                                 const std::vector<json>& now) {
  std::map<std::string, const json*> runs;
  std::string held;
  for (const auto& [name, s] : baseline.at("studies").items())
    held += (held.empty() ? "" : ", ") + name;
  for (const auto& r : now) {
    const std::string name = r.value("study", "");
    if (!baseline.at("studies").contains(name))
      throw InvalidInputError("gate: the run is of study '" + name +
                              "'; the baseline holds the studies " + held);
    const json& want = baseline["studies"][name].value("build", json::object());
    const json& have = r.value("build", json::object());
    if (!want.empty() && want != have)
      throw InvalidInputError("gate: study '" + name + "' was run by a " + have.dump() +
                              " build; the baseline was made by a " + want.dump() +
                              " build, whose numbers differ in their last digits");
    runs[name] = &r;
  }
  for (const auto& [name, s] : baseline.at("studies").items())
    if (!runs.count(name))
      throw InvalidInputError("gate: the baseline holds study '" + name +
                              "' but no run of it was given");
  return runs;
}

void compare_study(const std::string& study, const json& base, const json& now, const json& rules,
                   GateResult& r) {
  const json& bc = base.at("configurations");
  const json& nc = now.at("configurations");
  for (const auto& [config, metrics] : bc.items()) {
    const json current = nc.value(config, json(nullptr));
    if (current.is_null()) {
      r.lines.push_back({study, config, "configuration", "present", "missing",
                         "every configuration of the baseline runs", GateDirection::Changed,
                         false});
      continue;
    }
    for (const auto& [metric, value] : metrics.items())
      r.lines.push_back(compare_metric(study, config, metric, value,
                                       current.value(metric, json(nullptr)), rules));
    for (const auto& [metric, value] : current.items())
      if (!metrics.contains(metric))
        r.lines.push_back({study, config, metric, "missing", text(value),
                           "a metric the baseline lacks: update the baseline",
                           GateDirection::Changed, false});
  }
  for (const auto& [config, metrics] : nc.items())
    if (!bc.contains(config))
      r.lines.push_back({study, config, "configuration", "missing", "present",
                         "a configuration (or method) the baseline lacks: update the baseline",
                         GateDirection::Changed, false});
}

// The largest vertex displacement between two meshes of the same
// connectivity; infinity when their vertex or triangle lists differ.
double largest_vertex_move(const TriangleMesh& a, const TriangleMesh& b) {
  if (a.vertices.size() != b.vertices.size() || a.triangles != b.triangles) return INFINITY;
  double d = 0;
  for (std::size_t v = 0; v < a.vertices.size(); ++v)
    d = std::max(d, (a.vertices[v] - b.vertices[v]).norm());
  return d;
}

// The run's saved surfaces against the baseline build's: largest and mean
// distance between them, both ways.
void compare_meshes(const std::string& study, const json& base, const fs::path& run_dir,
                    const fs::path& mesh_dir, GateResult& r) {
  for (const auto& name : base.value("meshes", std::vector<std::string>{})) {
    const fs::path mine = run_dir / "meshes" / name;
    const std::string config = fs::path(name).stem().string();
    if (!fs::exists(mine)) {
      r.lines.push_back({study, config, "mesh_distance_mm", "0", "missing",
                         "every surface of the baseline is saved by the run",
                         GateDirection::Changed, false});
      continue;
    }
    const TriangleMesh now_mesh = read_mesh(mine);
    const MeshValidity v = check_validity(now_mesh);
    r.lines.push_back({study, config, "mesh_valid", "true", v.valid() ? "true" : v.summary(),
                       "every saved surface closed, manifold and oriented (check_validity)",
                       v.valid() ? GateDirection::Unchanged : GateDirection::Worse, v.valid()});
    const TriangleMesh base_mesh = read_mesh(mesh_dir / study / name);
    const double moved = largest_vertex_move(now_mesh, base_mesh);
    const bool same = moved <= kGateMeshTolerance;
    std::string now_text = text(moved);
    if (!same) {  // a real change: say how far the surface moved
      SurfaceDistanceParams sp;
      sp.hausdorff_bound_mm = 0.01;
      const SurfaceDistance d = surface_distance(now_mesh, base_mesh, sp);
      now_text = "Hausdorff " + text(d.hausdorff_mm) + " mm, mean " + text(d.mean_mm) + " mm";
    }
    r.lines.push_back({study, config, "mesh_distance_mm", "0", now_text,
                       "the baseline build's surface: same triangles, vertices within 1e-6 mm",
                       same ? GateDirection::Unchanged : GateDirection::Changed, same});
  }
}

}  // namespace

json default_gate_rules() { return {{"median_time_ms", {{"kind", "shown"}}}}; }

bool GateResult::passed() const {
  return std::all_of(lines.begin(), lines.end(), [](const GateLine& l) { return l.passed; });
}

std::string GateResult::table(bool all_lines) const {
  std::ostringstream os;
  std::map<std::string, std::pair<int, int>> counts;  // study -> (lines, failed)
  for (const auto& l : lines) {
    auto& c = counts[l.study];
    ++c.first;
    c.second += l.passed ? 0 : 1;
    if (l.passed && !all_lines) continue;
    os << (l.passed ? "pass " : "FAIL ") << l.study << " " << l.configuration << " " << l.metric
       << ": " << l.baseline << " -> " << l.now << " (" << direction_name(l.direction) << "; "
       << l.rule << ")\n";
  }
  for (const auto& [study, c] : counts)
    os << "study " << study << ": " << c.first - c.second << " of " << c.first << " metrics pass\n";
  os << (passed() ? "gate: PASSED\n" : "gate: FAILED\n");
  return os.str();
}

GateResult run_gate(const json& baseline, const std::vector<json>& now,
                    const std::vector<fs::path>& run_dirs, const fs::path& baseline_meshes) {
  if (!baseline.is_object() || baseline.value("format", "") != "rvbench-gate-baseline" ||
      baseline.value("version", 0) != kBaselineVersion || !baseline.contains("studies"))
    throw InvalidInputError("gate: the baseline is not an rvbench-gate-baseline version " +
                            std::to_string(kBaselineVersion) + " file");
  const json rules = baseline.value("rules", default_gate_rules());
  const auto runs = runs_by_study(baseline, now);
  GateResult r;
  for (const auto& [study, base] : baseline.at("studies").items()) {
    compare_study(study, base, *runs.at(study), rules, r);
    for (std::size_t k = 0; k < now.size(); ++k)
      if (now[k].value("study", "") == study)
        compare_meshes(study, base, run_dirs[k], baseline_meshes, r);
  }
  return r;
}

json make_baseline(const std::vector<json>& now, const std::vector<fs::path>& run_dirs,
                   const fs::path& baseline_meshes) {
  json studies = json::object();
  for (std::size_t k = 0; k < now.size(); ++k) {
    const std::string name = now[k].value("study", "");
    json s = {{"build", now[k].value("build", json::object())},
              {"configurations", now[k].at("configurations")},
              {"meshes", json::array()}};
    const fs::path meshes = run_dirs[k] / "meshes";
    if (fs::is_directory(meshes)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(meshes))
        if (e.path().extension() == ".vtp") files.push_back(e.path());
      std::sort(files.begin(), files.end());
      fs::remove_all(baseline_meshes / name);
      fs::create_directories(baseline_meshes / name);
      for (const auto& f : files) {
        fs::copy_file(f, baseline_meshes / name / f.filename());
        s["meshes"].push_back(f.filename().string());
      }
    }
    studies[name] = s;
  }
  return {{"format", "rvbench-gate-baseline"},
          {"version", kBaselineVersion},
          {"rules", default_gate_rules()},
          {"studies", studies}};
}

}  // namespace rvbench::studies
