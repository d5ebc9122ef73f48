#include "studies/case_result.h"

#include <cmath>
#include <type_traits>

namespace rvbench::studies {
using nlohmann::json;

namespace {

const char* const kRegionNames[] = {"base", "mid", "apex"};

// A number as written: NaN and infinities are written as null (JSON has no
// such numbers) and read back as NaN.
double number(const json& j) { return j.is_null() ? std::nan("") : j.get<double>(); }
double number(const json& j, const char* key) { return number(j.at(key)); }

template <class T>
void put(json& j, const char* key, const std::optional<T>& v) {
  if (v) j[key] = *v;
}
template <class T>
void get(const json& j, const char* key, std::optional<T>& v) {
  if (!j.contains(key)) return;
  if constexpr (std::is_same_v<T, double>)
    v = number(j, key);
  else
    v = j.at(key).get<T>();
}

void mesh_to_json(json& v, const MeshMeasures& m) {
  v["valid"] = m.valid;
  if (!m.valid) v["defects"] = m.defects;
  v["genus"] = m.genus;
  v["triangles"] = m.triangles;
  v["share_min_angle_30"] = m.share_min_angle_30;
  v["min_angle_deg"] = m.min_angle_deg;
  v["angle_histogram_5deg"] = m.angle_histogram_5deg;
  v["radius_ratio_histogram"] = m.radius_ratio_histogram;
}
std::optional<MeshMeasures> mesh_from_json(const json& v) {
  if (!v.contains("valid")) return std::nullopt;
  MeshMeasures m;
  m.valid = v.at("valid").get<bool>();
  m.defects = v.value("defects", std::string());
  m.genus = v.at("genus").get<int>();
  m.triangles = v.at("triangles").get<std::size_t>();
  m.share_min_angle_30 = number(v, "share_min_angle_30");
  m.min_angle_deg = number(v, "min_angle_deg");
  m.angle_histogram_5deg = v.at("angle_histogram_5deg").get<std::vector<int>>();
  m.radius_ratio_histogram = v.at("radius_ratio_histogram").get<std::vector<int>>();
  return m;
}

void surface_to_json(json& v, const SurfaceDistanceResult& s) {
  v["hausdorff_mm"] = s.hausdorff_mm;
  v["mean_distance_mm"] = s.mean_mm;
  v["p95_distance_mm"] = s.p95_mm;
  v["distance_bound_mm"] = s.bound_mm;
  if (s.regions) {
    json regions;
    for (std::size_t k = 0; k < 3; ++k) {
      const auto& r = (*s.regions)[k];
      regions[kRegionNames[k]] = {{"mean_mm", r.mean_mm},
                                  {"p95_mm", r.p95_mm},
                                  {"max_mm", r.max_mm},
                                  {"samples", r.samples}};
    }
    v["region_distance"] = regions;
  }
}
std::optional<SurfaceDistanceResult> surface_from_json(const json& v) {
  if (!v.contains("hausdorff_mm")) return std::nullopt;
  SurfaceDistanceResult s;
  s.hausdorff_mm = number(v, "hausdorff_mm");
  s.mean_mm = number(v, "mean_distance_mm");
  s.p95_mm = number(v, "p95_distance_mm");
  s.bound_mm = number(v, "distance_bound_mm");
  if (v.contains("region_distance")) {
    s.regions.emplace();
    for (std::size_t k = 0; k < 3; ++k) {
      const json& r = v.at("region_distance").at(kRegionNames[k]);
      (*s.regions)[k] = {number(r, "mean_mm"), number(r, "p95_mm"), number(r, "max_mm"),
                         r.at("samples").get<int>()};
    }
  }
  return s;
}

// The optional scalar fields of a case by their names in "values": one list
// for writing and reading.
template <class Case, class Visit>
void visit_optional_fields(Case& c, Visit&& visit) {
  visit("volume_ml", c.volume_ml);
  visit("contoured_slices", c.contoured_slices);
  visit("volume_cut_ml", c.volume_cut_ml);
  visit("volume_smoothed_ml", c.volume_smoothed_ml);
  visit("failure_reason", c.failure_reason);
  visit("stderr_tail", c.stderr_tail);
  visit("time_ms", c.time_ms);
  visit("method_ms", c.method_ms);
  visit("command_ms", c.command_ms);
  visit("stage_ms", c.stage_ms);
}

}  // namespace

void to_json(json& j, const CaseResult& c) {
  json v = json::object();
  visit_optional_fields(c, [&v](const char* key, const auto& field) { put(v, key, field); });
  if (!c.warnings.empty()) v["warnings"] = c.warnings;
  if (c.mesh) mesh_to_json(v, *c.mesh);
  if (c.surface) surface_to_json(v, *c.surface);
  if (c.truth) {
    v["truth_ml"] = c.truth->truth_ml;
    v["error_ml"] = c.truth->error_ml;
    v["error_percent"] = c.truth->error_percent;
  }
  v["complete"] = c.complete;
  j = {{"key", c.key},       {"subject", c.subject}, {"variant", c.variant}, {"frame", c.frame},
       {"method", c.method}, {"status", c.status},   {"error", c.error},     {"values", v}};
}

void from_json(const json& j, CaseResult& c) {
  c = CaseResult{};
  c.key = j.at("key").get<std::string>();
  c.subject = j.at("subject").get<std::string>();
  c.variant = j.at("variant").get<std::string>();
  c.frame = j.at("frame").get<int>();
  c.method = j.at("method").get<std::string>();
  const std::string status = j.at("status").get<std::string>();
  if (status != "ok" && status != "failed")
    throw json::other_error::create(501, "unknown case status '" + status + "'", &j);
  c.status = status == "ok" ? CaseStatus::Ok : CaseStatus::Failed;
  c.error = j.value("error", "");
  const json v = j.value("values", json::object());
  visit_optional_fields(c, [&v](const char* key, auto& field) { get(v, key, field); });
  c.warnings = v.value("warnings", std::vector<std::string>{});
  c.mesh = mesh_from_json(v);
  c.surface = surface_from_json(v);
  if (v.contains("truth_ml"))
    c.truth =
        TruthComparison{number(v, "truth_ml"), number(v, "error_ml"), number(v, "error_percent")};
  c.complete = v.value("complete", true);
}

}  // namespace rvbench::studies
