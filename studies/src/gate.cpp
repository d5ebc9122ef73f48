#include "studies/gate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include "metrics/agreement.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/study.h"

namespace rvbench::studies {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Per case key: time_ms from timings.csv (wall times are kept out of the
// results files).
std::map<std::string, double> case_times(const fs::path& run_dir) {
  std::map<std::string, double> out;
  if (!fs::exists(run_dir / "timings.csv")) return out;
  std::istringstream in(read_text_file(run_dir / "timings.csv"));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const auto a = line.find(','), b = line.find(',', a + 1), c = line.find(',', b + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    std::string key = line.substr(0, a);
    key.erase(std::remove(key.begin(), key.end(), '"'), key.end());
    const std::string t = line.substr(b + 1, c == std::string::npos ? c : c - b - 1);
    if (!t.empty()) out[key] = std::stod(t);
  }
  return out;
}

// The metrics of one configuration's cases.
struct Tally {
  int cases = 0, failed = 0, with_mesh = 0, valid = 0, max_genus = 0;
  std::vector<double> error, abs_error, mean_d, p95_d, haus_d, share, times;
  std::array<std::vector<double>, 3> region_d;  // base, mid, apex thirds
  json volumes = json::array();

  void add(const CaseResult& c, const std::map<std::string, double>& times_by_key) {
    ++cases;
    if (const auto t = times_by_key.find(c.key); t != times_by_key.end())
      times.push_back(t->second);
    if (!c.ok()) {
      ++failed;
      return;
    }
    if (c.volume_ml) volumes.push_back(json::array({c.frame, *c.volume_ml}));
    if (c.truth) {
      error.push_back(c.truth->error_percent);
      abs_error.push_back(std::abs(c.truth->error_percent));
    }
    if (c.surface) {
      mean_d.push_back(c.surface->mean_mm);
      p95_d.push_back(c.surface->p95_mm);
      haus_d.push_back(c.surface->hausdorff_mm);
      if (c.surface->regions)
        for (std::size_t k = 0; k < 3; ++k)
          if ((*c.surface->regions)[k].samples > 0)
            region_d[k].push_back((*c.surface->regions)[k].mean_mm);
    }
    if (c.mesh) {
      ++with_mesh;
      valid += c.mesh->valid ? 1 : 0;
      max_genus = std::max(max_genus, c.mesh->genus);
      share.push_back(c.mesh->share_min_angle_30);
    }
  }

  json metrics() const {
    json j = {{"cases", cases}, {"failed_cases", failed}, {"volumes_ml", volumes}};
    if (!error.empty()) {
      j["volume_bias_percent"] = mean(error);
      j["mean_abs_volume_error_percent"] = mean(abs_error);
    }
    if (!mean_d.empty()) {
      j["mean_distance_mm"] = mean(mean_d);
      j["p95_distance_mm"] = mean(p95_d);
      j["hausdorff_mm"] = *std::max_element(haus_d.begin(), haus_d.end());
      const char* names[] = {"base_mean_distance_mm", "mid_mean_distance_mm",
                             "apex_mean_distance_mm"};
      for (std::size_t k = 0; k < 3; ++k)
        if (!region_d[k].empty()) j[names[k]] = mean(region_d[k]);
    }
    if (with_mesh > 0) {
      j["valid_percent"] = 100.0 * valid / with_mesh;
      j["max_genus"] = max_genus;
      j["share_min_angle_30_percent"] = 100.0 * mean(share);
    }
    if (!times.empty()) j["median_time_ms"] = median(times);
    return j;
  }
};

}  // namespace

json gate_metrics(const fs::path& run_dir) {
  const auto results = read_case_results(run_dir);
  if (results.empty()) throw InvalidInputError("gate: '" + run_dir.string() + "' holds no results");
  const json study = json::parse(read_text_file(run_dir / "study.json"));
  json build = json::object();
  if (fs::exists(run_dir / "build.json"))
    build = json::parse(read_text_file(run_dir / "build.json")).value("build", json::object());
  const auto times = case_times(run_dir);
  std::map<std::string, Tally> tallies;
  for (const auto& c : results) tallies[c.subject + "/" + c.variant + "/" + c.method].add(c, times);
  json configurations = json::object();
  for (const auto& [key, t] : tallies) configurations[key] = t.metrics();
  return {{"study", study.value("name", "")}, {"build", build}, {"configurations", configurations}};
}

}  // namespace rvbench::studies
