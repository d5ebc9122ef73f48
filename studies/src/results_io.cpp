// A run folder's case files in, its results files out.
#include <algorithm>
#include <iomanip>
#include <sstream>

#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/study.h"

namespace rvbench::studies {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number()) {
    std::ostringstream os;
    os << std::setprecision(10) << v.get<double>();
    return os.str();
  }
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  std::replace(s.begin(), s.end(), '"', '\'');
  return "\"" + s + "\"";
}

// The columns of results.csv beside key, subject, variant, frame, method,
// status and error; of timings.csv beside key and method.
const std::vector<std::string> kResultColumns = {
    "volume_ml",          "truth_ml",         "error_ml",        "error_percent",
    "hausdorff_mm",       "mean_distance_mm", "p95_distance_mm", "distance_bound_mm",
    "share_min_angle_30", "min_angle_deg",    "valid",           "genus",
    "triangles",          "contoured_slices", "volume_cut_ml",   "volume_smoothed_ml"};
const std::vector<std::string> kStageColumns = {
    "stack_ms",  "points_ms", "delaunay_ms", "graph_ms",    "maxflow_ms", "extract_ms",
    "smooth_ms", "remesh_ms", "restore_ms",  "validity_ms", "total_ms"};

std::string optional_cell(const json& values, const std::string& key) {
  return values.contains(key) ? csv_cell(values[key]) : "";
}

void write_csv_row(std::ostream& csv, const CaseResult& c, const json& values) {
  csv << csv_cell(c.key) << "," << csv_cell(c.subject) << "," << csv_cell(c.variant) << ","
      << c.frame << "," << csv_cell(c.method) << "," << (c.ok() ? "ok" : "failed");
  for (const auto& col : kResultColumns) csv << "," << optional_cell(values, col);
  csv << "," << (c.error.empty() ? "" : csv_cell(c.error)) << "\n";
}

void write_timings_row(std::ostream& timings, const CaseResult& c, const json& values) {
  timings << csv_cell(c.key) << "," << csv_cell(c.method) << ","
          << optional_cell(values, "time_ms");
  for (const char* t : {"method_ms", "command_ms"}) timings << "," << optional_cell(values, t);
  const json stages = values.value("stage_ms", json::object());
  for (const auto& st : kStageColumns) timings << "," << optional_cell(stages, st);
  timings << "\n";
}

}  // namespace

std::vector<CaseResult> read_case_results(const fs::path& run_dir) {
  std::vector<CaseResult> out;
  const fs::path dir = run_dir / "cases";
  if (!fs::is_directory(dir))
    throw InvalidInputError("'" + run_dir.string() + "' holds no cases/ folder: not a study run");
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json" || e.path().filename().string().front() == '.') continue;
    try {
      const json j = json::parse(read_text_file(e.path()));
      for (const auto& c : j.at("cases")) out.push_back(c.get<CaseResult>());
    } catch (const json::exception& ex) {
      throw InvalidInputError("'" + e.path().string() + "': unreadable case file (" + ex.what() +
                              ")");
    }
  }
  std::sort(out.begin(), out.end(),
            [](const CaseResult& a, const CaseResult& b) { return a.key < b.key; });
  return out;
}

void write_results(const std::vector<CaseResult>& results, const json& study_json,
                   const fs::path& out_dir) {
  // Wall times differ from run to run: they go to timings.csv, so that
  // results.csv and results.jsonl are identical for the same study.
  std::ostringstream csv, jsonl, timings;
  timings << "key,method,time_ms,method_ms,command_ms";
  for (const auto& st : kStageColumns) timings << "," << st;
  timings << "\n";
  csv << "key,subject,variant,frame,method,status";
  for (const auto& c : kResultColumns) csv << "," << c;
  csv << ",error\n";
  for (const auto& c : results) {
    json j = c;
    write_csv_row(csv, c, j["values"]);
    write_timings_row(timings, c, j["values"]);
    for (const char* t : kCaseTimeFields) j["values"].erase(t);
    jsonl << j.dump() << "\n";
  }
  write_file_atomically(out_dir / "timings.csv", timings.str());
  write_file_atomically(out_dir / "results.csv", csv.str());
  write_file_atomically(out_dir / "results.jsonl", jsonl.str());
  write_file_atomically(out_dir / "subjects.json", subject_summaries(results).dump(1) + "\n");
  write_file_atomically(out_dir / "study.json", study_json.dump(1) + "\n");
}

}  // namespace rvbench::studies
