#pragma once
// One case of a study (subject x variant x frame x method) and what was
// measured on it. Written once per case (cases/*.json), then as a row of
// results.csv and a line of results.jsonl: to_json / from_json below are the
// only place its fields are named.
#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "recon/diagnostics.h"

namespace rvbench::studies {

enum class CaseStatus { Ok, Failed };
NLOHMANN_JSON_SERIALIZE_ENUM(CaseStatus, {{CaseStatus::Ok, "ok"}, {CaseStatus::Failed, "failed"}})

/// Quality and topology of a method's surface.
struct MeshMeasures {
  bool valid = false;
  std::string defects;  ///< MeshValidity::summary() when not valid, else empty.
  int genus = 0;        ///< A ventricle is a topological sphere: genus 0.
  std::size_t triangles = 0;
  double share_min_angle_30 = 0;  ///< Share of triangles whose smallest angle is >= 30 deg.
  double min_angle_deg = 0;
  std::vector<int> angle_histogram_5deg;  ///< Smallest angle per triangle, 5 deg bins.
  std::vector<int> radius_ratio_histogram;
};

/// Distances between the surface and the true one over one region.
struct RegionDistanceResult {
  double mean_mm = 0, p95_mm = 0, max_mm = 0;
  int samples = 0;  ///< 0: no sample fell in the region.
};

/// Distances between the surface and the true one (phantoms, ED and ES or
/// the study's surface_frames), with their bound.
struct SurfaceDistanceResult {
  double hausdorff_mm = 0, mean_mm = 0, p95_mm = 0;
  double bound_mm = 0;  ///< |reported - exact Hausdorff| <= bound_mm.
  /// Base, mid and apex thirds along the stack normal, when the input says
  /// which end is the base.
  std::optional<std::array<RegionDistanceResult, 3>> regions;
};

/// The volume against the phantom's exact one.
struct TruthComparison {
  double truth_ml = 0, error_ml = 0, error_percent = 0;
};

struct CaseResult {
  std::string key;  ///< subject/variant/frame/method, unique and sortable
  std::string subject, variant, method;
  int frame = 0;
  CaseStatus status = CaseStatus::Ok;
  std::string error;  ///< Why it failed.

  std::optional<double> volume_ml;
  std::optional<int> contoured_slices;
  /// The graph cut's volume from the cut and after smoothing (mL).
  std::optional<double> volume_cut_ml, volume_smoothed_ml;
  std::vector<std::string> warnings;  ///< Input repairs, contours left out, ...
  std::optional<MeshMeasures> mesh;   ///< Surface methods.
  std::optional<SurfaceDistanceResult> surface;
  std::optional<TruthComparison> truth;
  /// The frame lacks no slice that both its neighbours have (ED and ES are
  /// taken from complete frames).
  bool complete = true;
  /// An external method's failure: one of ExternalMethodError's reasons, and
  /// the tail of its stderr.
  std::optional<std::string> failure_reason, stderr_tail;
  // Wall times (ms): they differ from run to run, so they go to timings.csv
  // and never into results.csv or results.jsonl.
  std::optional<double> time_ms;                ///< The whole case, measurements included.
  std::optional<double> method_ms;              ///< The method alone.
  std::optional<double> command_ms;             ///< An external command.
  std::optional<recon::StageTimings> stage_ms;  ///< The graph cut's stages.

  bool ok() const { return status == CaseStatus::Ok; }
};

/// {"key", "subject", "variant", "frame", "method", "status", "error",
/// "values": {...}}; `values` holds the optional fields that are set, flat
/// (the distances as hausdorff_mm, mean_distance_mm, ...).
void to_json(nlohmann::json& j, const CaseResult& c);
/// Throws nlohmann::json::exception for a missing or mistyped field.
void from_json(const nlohmann::json& j, CaseResult& c);

/// The wall-time fields, dropped from results.jsonl.
inline constexpr const char* kCaseTimeFields[] = {"time_ms", "method_ms", "command_ms", "stage_ms"};

}  // namespace rvbench::studies
