#include "studies/gate.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/study.h"

namespace rvbench::studies {
namespace fs = std::filesystem;
using nlohmann::json;

json gate_metrics(const fs::path& run_dir) {
  const auto results = read_case_results(run_dir);
  if (results.empty()) throw InvalidInputError("gate: '" + run_dir.string() + "' holds no results");
  struct Acc {
    double abs_err = 0, dist = 0, share = 0;
    int n_err = 0, n_dist = 0, n_share = 0, valid = 0, graph = 0, failed = 0;
    std::vector<double> times;
  };
  std::map<std::string, Acc> acc;
  for (const auto& c : results) {
    auto& a = acc[c.method];
    if (!c.ok()) {
      ++a.failed;
      if (c.time_ms) a.times.push_back(*c.time_ms);
      continue;
    }
    if (c.truth) {
      a.abs_err += std::abs(c.truth->error_percent);
      ++a.n_err;
    }
    if (c.surface) {
      a.dist += c.surface->mean_mm;
      ++a.n_dist;
    }
    if (c.mesh) {
      a.share += c.mesh->share_min_angle_30;
      ++a.n_share;
      ++a.graph;
      a.valid += c.mesh->valid ? 1 : 0;
    }
    if (c.time_ms) a.times.push_back(*c.time_ms);
  }
  json out = json::object();
  for (auto& [m, a] : acc) {
    json j;
    if (a.n_err) j["mean_abs_volume_error_percent"] = a.abs_err / a.n_err;
    if (a.n_dist) j["mean_distance_mm"] = a.dist / a.n_dist;
    if (a.graph) j["valid_percent"] = 100.0 * a.valid / (a.graph + a.failed);
    if (a.n_share) j["share_min_angle_30_percent"] = 100.0 * a.share / a.n_share;
    j["failed_cases"] = a.failed;
    if (!a.times.empty()) {
      std::sort(a.times.begin(), a.times.end());
      j["median_time_ms"] = a.times[a.times.size() / 2];
    }
    out[m] = j;
  }
  return out;
}

json default_gate_rules() {
  return {{"mean_abs_volume_error_percent", {{"max_increase", 0.2}}},
          {"mean_distance_mm", {{"max_increase", 0.2}}},
          {"valid_percent", {{"max_decrease", 0.0}}},
          {"share_min_angle_30_percent", {{"max_decrease", 1.0}}},
          {"failed_cases", {{"max_increase", 0.0}}},
          {"median_time_ms", {{"report_only", true}}}};
}

bool GateResult::passed() const {
  return std::all_of(lines.begin(), lines.end(), [](const GateLine& l) { return l.passed; });
}

std::string GateResult::table() const {
  std::ostringstream os;
  os << std::left << std::setw(18) << "method" << std::setw(32) << "metric" << std::right
     << std::setw(12) << "baseline" << std::setw(12) << "now"
     << "  " << std::left << std::setw(22) << "rule"
     << "result\n";
  for (const auto& l : lines)
    os << std::left << std::setw(18) << l.method << std::setw(32) << l.metric << std::right
       << std::fixed << std::setprecision(3) << std::setw(12) << l.baseline << std::setw(12)
       << l.now << "  " << std::left << std::setw(22) << l.rule << (l.passed ? "pass" : "FAIL")
       << "\n";
  os << (passed() ? "gate: PASSED\n" : "gate: FAILED\n");
  return os.str();
}

GateResult run_gate(const json& baseline, const json& now) {
  if (!baseline.is_object() || baseline.value("format", "") != "rvbench-gate-baseline" ||
      baseline.value("version", 0) != 1)
    throw InvalidInputError("gate: the baseline is not an rvbench-gate-baseline version 1 file");
  const json rules = baseline.value("rules", default_gate_rules());
  GateResult r;
  for (const auto& [method, metrics] : baseline.at("metrics").items()) {
    if (!now.contains(method))
      throw InvalidInputError("gate: method '" + method +
                              "' of the baseline is missing from the results");
    for (const auto& [metric, base_value] : metrics.items()) {
      if (!rules.contains(metric)) continue;
      GateLine l;
      l.method = method;
      l.metric = metric;
      l.baseline = base_value.get<double>();
      if (!now[method].contains(metric)) {
        l.now = NAN;
        l.passed = false;
        l.rule = "metric missing now";
        r.lines.push_back(l);
        continue;
      }
      l.now = now[method][metric].get<double>();
      const json& rule = rules[metric];
      std::ostringstream rs;
      if (rule.value("report_only", false)) {
        l.passed = true;
        rs << "shown, not gated";
      } else if (rule.contains("max_increase")) {
        const double m = rule["max_increase"].get<double>();
        l.passed = l.now <= l.baseline + m + 1e-12;
        rs << "rise <= " << m;
      } else if (rule.contains("max_decrease")) {
        const double m = rule["max_decrease"].get<double>();
        l.passed = l.now >= l.baseline - m - 1e-12;
        rs << "fall <= " << m;
      } else if (rule.contains("max_ratio")) {
        const double m = rule["max_ratio"].get<double>();
        const double floor = rule.value("floor", 0.0);  // below it, times are noise
        l.passed = l.now <= std::max(l.baseline, floor) * m;
        rs << "ratio <= " << m;
        if (floor > 0) rs << " (>= " << floor << ")";
      }
      l.rule = rs.str();
      r.lines.push_back(l);
    }
  }
  return r;
}

json make_baseline(const json& metrics, const std::string& study_name) {
  return {{"format", "rvbench-gate-baseline"},
          {"version", 1},
          {"study", study_name},
          {"rules", default_gate_rules()},
          {"metrics", metrics}};
}

}  // namespace rvbench::studies
