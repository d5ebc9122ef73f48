#pragma once
// Regression gate: a study's results against a committed baseline under
// per-metric rules.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rvbench::studies {

/// Per-method gate metrics from a run folder: mean_abs_volume_error_percent,
/// mean_distance_mm, valid_percent, share_min_angle_30_percent,
/// failed_cases, median_time_ms (from timings.csv).
nlohmann::json gate_metrics(const std::filesystem::path& run_dir);

struct GateLine {
  std::string method, metric, rule;
  double baseline = 0, now = 0;
  bool passed = true;
};

struct GateResult {
  std::vector<GateLine> lines;
  bool passed() const;
  std::string table() const;
};

/// Default rules: mean |volume error| may rise by <= 0.2 percentage points;
/// mean surface distance by <= 0.2 mm; valid meshes stay 100 % (no fewer
/// than the baseline); the share of triangles with minimum angle >= 30 deg
/// may fall by <= 1 point; failed cases may not increase. The median wall
/// time per case is shown but not gated: wall time in a test depends on the
/// load of the machine (seen: 3x under concurrent runs); speed is measured
/// by the Google Benchmark programs. A baseline may still set
/// {"max_ratio": r, "floor": ms} for it on a quiet machine.
nlohmann::json default_gate_rules();

/// Compares; throws InvalidInputError for a malformed baseline or a method
/// missing from the results.
GateResult run_gate(const nlohmann::json& baseline, const nlohmann::json& now);

/// A baseline from current metrics (for --update).
nlohmann::json make_baseline(const nlohmann::json& metrics, const std::string& study_name);

}  // namespace rvbench::studies
