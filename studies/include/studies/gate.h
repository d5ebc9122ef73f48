#pragma once
// The regression gate: study runs against a committed baseline. Every
// metric of every configuration (phantom variant or real input) and method
// is compared; the numbers are deterministic, so the tolerances are the last
// digits of a double, and any real change fails until the baseline is
// updated on purpose (studies/docs/gate.md).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rvbench::studies {

/// One study run's gate metrics:
///   {"study": NAME, "build": {...build.json's configuration...},
///    "configurations": {"VARIANT/METHOD": {METRIC: value, ...}, ...}}
/// Metrics of a configuration (those its cases have): cases, failed_cases,
/// volume_bias_percent (mean signed error against truth),
/// mean_abs_volume_error_percent, mean_distance_mm and p95_distance_mm (mean
/// over the cases), hausdorff_mm (the largest), base_, mid_ and
/// apex_mean_distance_mm (the thirds along the stack, where the cases have
/// them), valid_percent, max_genus,
/// share_min_angle_30_percent (mean), volumes_ml (every case's volume, by
/// frame), median_time_ms (from timings.csv; shown, not gated). Throws
/// InvalidInputError for a folder that is not a study run.
nlohmann::json gate_metrics(const std::filesystem::path& run_dir);

/// Where a metric moved (lower is better for errors, distances, failures
/// and genus; higher for validity and angle share; nearer 0 for the bias).
enum class GateDirection { Unchanged, Better, Worse, Changed };

struct GateLine {
  std::string study, configuration, metric;
  std::string baseline, now;  ///< Values as text (numbers, lists, "missing").
  std::string rule;           ///< The rule and where its tolerance comes from.
  GateDirection direction = GateDirection::Unchanged;
  bool passed = true;
};

struct GateResult {
  std::vector<GateLine> lines;
  bool passed() const;
  /// Every line that failed, then one line per study with the counts.
  std::string table(bool all_lines = false) const;
};

/// The rules: every gated metric unchanged within kGateRelativeTolerance
/// (mesh distances to the baseline's surfaces within kGateMeshTolerance);
/// times shown only. A baseline's "rules" object may relax a metric, e.g.
/// {"share_min_angle_30_percent": {"may_improve": true}} lets it rise without
/// an update.
nlohmann::json default_gate_rules();

/// Relative tolerance of a deterministic number: the runs print 17
/// significant digits and sum in a fixed order, so two runs of one build
/// agree to the last digit; 1e-9 leaves room for nothing else.
inline constexpr double kGateRelativeTolerance = 1e-9;
/// A saved surface against the baseline build's: the same triangles and
/// every vertex within this distance (mm). One build writes the same mesh
/// to the last digit; 1e-6 mm is below anything a change of the method
/// moves. A surface that moved further is reported with its Hausdorff and
/// mean distance to the baseline's.
inline constexpr double kGateMeshTolerance = 1e-6;

/// Compares runs (one per study of the baseline) with the baseline. Throws
/// InvalidInputError for a malformed baseline, a run of a study the baseline
/// does not hold, a study of the baseline without a run, or a run from
/// another build configuration (naming both).
GateResult run_gate(const nlohmann::json& baseline, const std::vector<nlohmann::json>& now,
                    const std::vector<std::filesystem::path>& run_dirs,
                    const std::filesystem::path& baseline_meshes);

/// A baseline from the runs' metrics (--update); the runs' saved meshes are
/// copied under `baseline_meshes/<study>/`.
nlohmann::json make_baseline(const std::vector<nlohmann::json>& now,
                             const std::vector<std::filesystem::path>& run_dirs,
                             const std::filesystem::path& baseline_meshes);

}  // namespace rvbench::studies
