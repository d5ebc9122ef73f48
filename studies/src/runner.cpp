#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <future>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <span>
#include <sstream>
#include <thread>

#include "metrics/agreement.h"
#include "metrics/distance.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "recon/baselines/disc_summation.h"
#include "recon/contours/contour_io.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/parallel_for.h"
#include "studies/study.h"

namespace rvbench::studies {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

// Base, mid and apex: thirds of the truth surface's extent along the
// short-axis stack normal, the base third at the end the input names
// (metadata "base_end": "first" = the lowest position). Empty when the
// input does not say which end is the base or has no short-axis slice.
struct SurfaceThirds {
  Eigen::Vector3d normal{0, 0, 1};
  double lo = 0, hi = 0;
  bool base_low = true;
  bool valid = false;
  int region_of(const Eigen::Vector3d& x) const {
    const double f = std::clamp((normal.dot(x) - lo) / (hi - lo), 0.0, 1.0);
    const int third = std::min(2, static_cast<int>(f * 3));  // 0 lowest
    return base_low ? third : 2 - third;                     // 0 base, 1 mid, 2 apex
  }
};
SurfaceThirds surface_thirds(const ContourSet& set, int frame,
                             const std::vector<Eigen::Vector3d>& truth_points) {
  SurfaceThirds t;
  const auto it = set.metadata.find("base_end");
  if (it == set.metadata.end() || (it->second != "first" && it->second != "last")) return t;
  t.base_low = it->second == "first";
  const Frame* f = nullptr;
  for (const auto& fr : set.frames)
    if (fr.index == frame) f = &fr;
  if (!f) return t;
  for (const auto& s : f->slices)
    if (s.view == "SAX" && !s.contours.empty()) {
      t.normal = s.geometry.normal();
      t.valid = true;
      break;
    }
  if (!t.valid || truth_points.empty()) return t;
  t.lo = t.hi = t.normal.dot(truth_points.front());
  for (const auto& p : truth_points) {
    t.lo = std::min(t.lo, t.normal.dot(p));
    t.hi = std::max(t.hi, t.normal.dot(p));
  }
  t.valid = t.hi > t.lo;
  return t;
}

struct Unit {
  std::string subject, variant;
  int subject_index = 0, variant_index = 0, input_index = -1;
  int frame = 0;
  std::string key() const {
    char f[16];
    std::snprintf(f, sizeof f, "%03d", frame);
    return subject + "/" + variant + "/" + f;
  }
  std::string file() const {
    std::string k = key();
    std::replace(k.begin(), k.end(), '/', '_');
    return k + ".json";
  }
};

json case_to_json(const CaseResult& c) {
  return {{"key", c.key},     {"subject", c.subject}, {"variant", c.variant},
          {"frame", c.frame}, {"method", c.method},   {"status", c.status},
          {"error", c.error}, {"values", c.values}};
}
CaseResult case_from_json(const json& j) {
  CaseResult c;
  c.key = j.at("key").get<std::string>();
  c.subject = j.at("subject").get<std::string>();
  c.variant = j.at("variant").get<std::string>();
  c.frame = j.at("frame").get<int>();
  c.method = j.at("method").get<std::string>();
  c.status = j.at("status").get<std::string>();
  c.error = j.value("error", "");
  c.values = j.value("values", json::object());
  return c;
}

// Loads inputs once per (subject, variant) or input, shared between threads.
class SeriesCache {
 public:
  explicit SeriesCache(const Study& s) : study_(s) {}
  struct Entry {
    ContourSet contours;
    std::optional<phantoms::Truth> truth;
    std::unique_ptr<phantoms::Shape> ed_shape;  ///< Of truth, parsed once for all its frames.
  };
  /// The entry of `u`. A thread that would wait for another thread's build
  /// first builds the entry of the first unit of `later` not yet cached (the
  /// next subject), so that no core idles while a series is generated.
  std::shared_ptr<const Entry> get(const Unit& u, std::span<const Unit> later = {}) {
    auto [fut, promise] = claim(u);
    if (promise) {  // this thread builds it; others wait on the future
      fulfil(*promise, u);
    } else if (fut.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
      for (const Unit& v : later) {
        auto [f2, p2] = claim(v);
        if (p2) {
          fulfil(*p2, v);
          break;
        }
      }
    }
    return fut.get();
  }

 private:
  using Promise = std::promise<std::shared_ptr<const Entry>>;
  using Future = std::shared_future<std::shared_ptr<const Entry>>;
  // The entry's future, and a promise when this thread is the one to build it.
  std::pair<Future, std::shared_ptr<Promise>> claim(const Unit& u) {
    const std::string key = u.subject + "/" + u.variant;
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = cache_.find(key);
    if (it != cache_.end()) return {it->second, nullptr};
    auto promise = std::make_shared<Promise>();
    Future fut = promise->get_future().share();
    cache_.emplace(key, fut);
    return {fut, promise};
  }
  void fulfil(Promise& promise, const Unit& u) {
    try {
      promise.set_value(build(u));
    } catch (...) {
      promise.set_exception(std::current_exception());
    }
  }
  std::shared_ptr<const Entry> build(const Unit& u) {
    auto e = std::make_shared<Entry>();
    if (u.input_index >= 0) {
      e->contours =
          recon::read_contours(study_.inputs[static_cast<std::size_t>(u.input_index)],
                               study_.input_options[static_cast<std::size_t>(u.input_index)]);
    } else {
      auto series = phantoms::generate_series(
          study_.variants[static_cast<std::size_t>(u.variant_index)].spec,
          study_.subjects[static_cast<std::size_t>(u.subject_index)], u.subject_index);
      e->contours = std::move(series.contours);
      e->truth = std::move(series.truth);
      if (study_.surface_frames != SurfaceFrames::None) {
        // Parsed once: the frames' shapes are transformed from it and share
        // its crease samples (computed by the first query, on the ED solid).
        e->ed_shape = phantoms::shape_from_json(e->truth->ed_shape);
      }
    }
    return e;
  }
  const Study& study_;
  std::mutex mutex_;
  std::map<std::string, std::shared_future<std::shared_ptr<const Entry>>> cache_;
};

// The cases of one unit, one per method; `only` (when not empty) names the
// methods to run. External methods work in work_dir/<method>/.
std::vector<CaseResult> run_unit(const Study& study, const Unit& u, const SeriesCache::Entry& e,
                                 const fs::path& work_dir, const std::set<std::string>& only = {}) {
  std::vector<CaseResult> out;
  const bool truth = e.truth.has_value();
  double truth_ml = 0;
  bool surface = false;
  std::unique_ptr<phantoms::Shape> shape;
  if (truth) {
    for (const auto& f : e.truth->frames)
      if (f.index == u.frame) truth_ml = f.volume_ml;
    const bool ed_es = u.frame == e.truth->ed_frame || u.frame == e.truth->es_frame;
    surface = study.surface_frames == SurfaceFrames::All ||
              (study.surface_frames == SurfaceFrames::EdEs && ed_es);
    if (surface) shape = e.truth->frame_shape(u.frame, *e.ed_shape);
  }
  const auto lacking = recon::incomplete_frames(e.contours);
  const bool complete = std::find(lacking.begin(), lacking.end(), u.frame) == lacking.end();
  for (const auto& m : study.methods) {
    if (!only.empty() && !only.count(m.name)) continue;
    CaseResult c;
    c.subject = u.subject;
    c.variant = u.variant;
    c.frame = u.frame;
    c.method = m.name;
    c.key = u.key() + "/" + m.name;
    const auto t0 = Clock::now();
    try {
      // A surface method's mesh (graph cut, peers, external), measured alike.
      TriangleMesh mesh;
      bool has_mesh = true;
      std::optional<MeshValidity> validity;
      if (m.kind == MethodKind::DiscSummation) {
        const auto ds = recon::disc_summation_volume(e.contours.frame(u.frame));
        c.values["volume_ml"] = ds.volume_ml;
        c.values["contoured_slices"] = ds.contoured_slices;
        has_mesh = false;
      } else if (m.kind == MethodKind::VoxelContours || m.kind == MethodKind::ShapeBased) {
        // The peers' results share their fields.
        auto take = [&](auto&& peer) {
          c.values["volume_ml"] = peer.volume_ml;
          c.values["contoured_slices"] = peer.contoured_slices;
          if (!peer.warnings.empty()) c.values["warnings"] = peer.warnings;
          mesh = std::move(peer.mesh);
        };
        const auto& frame = e.contours.frame(u.frame);
        if (m.kind == MethodKind::VoxelContours)
          take(recon::voxel_contours_surface(frame, e.contours.source, m.voxel));
        else
          take(recon::shape_based_surface(frame, e.contours.source, m.shape));
      } else if (m.kind == MethodKind::External) {
        try {
          auto ex = run_external_method(m.external, e.contours, u.frame, work_dir / m.name);
          c.values["command_ms"] = ex.wall_ms;
          if (!ex.warnings.empty()) c.values["warnings"] = ex.warnings;
          c.values["volume_ml"] = ex.volume_ml;
          if (ex.mesh) {
            validity = ex.validity;
            mesh = std::move(*ex.mesh);
          } else {
            has_mesh = false;
          }
        } catch (const ExternalMethodError& ex) {
          c.values["failure_reason"] = ex.reason;
          c.values["stderr_tail"] = ex.stderr_tail;
          c.values["command_ms"] = ex.wall_ms;
          throw;
        }
      } else {
        auto r = recon::reconstruct_frame(e.contours, u.frame, m.params);
        c.values["volume_ml"] = r.volume_ml;
        c.values["contoured_slices"] = r.contoured_slices;
        c.values["stage_ms"] = r.timings;
        // Input repairs and contours left out of the surface, for the report.
        if (!r.warnings.empty()) c.values["warnings"] = r.warnings;
        validity = r.validity;
        mesh = std::move(r.mesh);
      }
      // The method's own time, without the measurements that follow.
      c.values["method_ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      if (has_mesh) {
        if (!validity) validity = check_validity(mesh);
        c.values["valid"] = validity->valid();
        if (!validity->valid()) c.values["defects"] = validity->summary();
        // A ventricle is a topological sphere: a handle (genus > 0) is a
        // topology error that volume and distance barely show.
        c.values["genus"] = validity->genus;
        c.values["triangles"] = mesh.triangles.size();
        MeshQualityParams qp;
        qp.all_measures = false;  // the study records only angle and radius-ratio figures
        const auto q = mesh_quality(mesh, qp);
        c.values["share_min_angle_30"] = q.share_min_angle_30;
        c.values["min_angle_deg"] = q.summary.at("min_angle_deg").min;
        c.values["angle_histogram_5deg"] = q.angle_histogram.counts;
        c.values["radius_ratio_histogram"] = q.radius_ratio_histogram.counts;
        if (surface) {
          constexpr double edge = 1.0;
          const auto samples = shape->surface_samples(edge);
          SurfaceDistanceParams sp;
          sp.sample_spacing_mm = study.surface_sample_spacing_mm;
          const SurfaceThirds thirds = surface_thirds(e.contours, u.frame, samples);
          if (thirds.valid) {
            sp.region_count = 3;
            sp.region_of = [&thirds](const Eigen::Vector3d& x) { return thirds.region_of(x); };
          }
          const auto d = surface_distance_to_truth(
              mesh,
              [&](const Eigen::Vector3d& x) {
                return shape->closest_surface_point(x).signed_distance_mm;
              },
              shape->distance_bound_mm(), samples, edge * std::sqrt(3.0), sp);
          c.values["hausdorff_mm"] = d.hausdorff_mm;
          c.values["mean_distance_mm"] = d.mean_mm;
          c.values["p95_distance_mm"] = d.p95_mm;
          c.values["distance_bound_mm"] = d.bound_mm;
          // Where on the surface the error falls.
          if (thirds.valid) {
            json regions;
            const char* names[] = {"base", "mid", "apex"};
            for (int k = 0; k < 3; ++k) {
              const auto& rd = d.regions[static_cast<std::size_t>(k)];
              regions[names[k]] = {{"mean_mm", rd.mean_mm},
                                   {"p95_mm", rd.p95_mm},
                                   {"max_mm", rd.max_mm},
                                   {"samples", rd.samples}};
            }
            c.values["region_distance"] = regions;
          }
        }
      }
      if (truth) {
        const double v = c.values["volume_ml"].get<double>();
        c.values["truth_ml"] = truth_ml;
        c.values["error_ml"] = v - truth_ml;
        c.values["error_percent"] = 100 * (v - truth_ml) / truth_ml;
      }
    } catch (const std::exception& ex) {
      c.status = "failed";
      c.error = ex.what();
    }
    c.values["complete"] = complete;
    c.values["time_ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    out.push_back(std::move(c));
  }
  return out;
}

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

}  // namespace

std::vector<CaseResult> read_case_results(const fs::path& run_dir) {
  std::vector<CaseResult> out;
  const fs::path dir = run_dir / "cases";
  if (!fs::is_directory(dir))
    throw InvalidInputError("'" + run_dir.string() + "' holds no cases/ folder: not a study run");
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json" || e.path().filename().string().front() == '.') continue;
    json j;
    try {
      j = json::parse(read_text_file(e.path()));
      for (const auto& c : j.at("cases")) out.push_back(case_from_json(c));
    } catch (const json::exception& ex) {
      throw InvalidInputError("'" + e.path().string() + "': unreadable case file (" + ex.what() +
                              ")");
    }
  }
  std::sort(out.begin(), out.end(),
            [](const CaseResult& a, const CaseResult& b) { return a.key < b.key; });
  return out;
}

json subject_summaries(const std::vector<CaseResult>& results) {
  // (subject, variant, method) -> frame -> volume; truth likewise.
  // ED and ES come from frames that do not lack a slice both neighbours
  // have (CaseResult "complete"); the excluded frames are listed.
  std::map<std::tuple<std::string, std::string, std::string>, std::map<int, double>> curves;
  std::map<std::tuple<std::string, std::string, std::string>, std::set<int>> excluded;
  for (const auto& c : results) {
    if (c.status != "ok") continue;
    const bool complete = c.values.value("complete", true);
    curves[{c.subject, c.variant, c.method}][c.frame] = c.values.at("volume_ml").get<double>();
    if (!complete) excluded[{c.subject, c.variant, c.method}].insert(c.frame);
    if (c.values.contains("truth_ml"))
      curves[{c.subject, c.variant, "truth"}][c.frame] = c.values["truth_ml"].get<double>();
  }
  json out = json::array();
  for (const auto& [k, curve] : curves) {
    const auto& skip = excluded[k];
    std::map<int, double> usable;
    for (const auto& [f, v] : curve)
      if (!skip.count(f)) usable[f] = v;
    // ED and ES are two frames: with fewer than two complete ones (a study
    // of ED and ES frames only, one of them lacking a slice) the incomplete
    // frames are used after all, and said so, rather than one frame
    // standing for both (a stroke volume of 0).
    const bool waived = usable.size() < 2 && curve.size() >= 2 && !skip.empty();
    if (usable.size() < 2) usable = curve;
    auto ed = std::max_element(usable.begin(), usable.end(),
                               [](auto& a, auto& b) { return a.second < b.second; });
    auto es = std::min_element(usable.begin(), usable.end(),
                               [](auto& a, auto& b) { return a.second < b.second; });
    json frames = json::array(), volumes = json::array();
    for (const auto& [f, v] : curve) {
      frames.push_back(f);
      volumes.push_back(v);
    }
    out.push_back({{"subject", std::get<0>(k)},
                   {"variant", std::get<1>(k)},
                   {"method", std::get<2>(k)},
                   {"frames", frames},
                   {"volume_ml", volumes},
                   {"ed_frame", ed->first},
                   {"es_frame", es->first},
                   {"edv_ml", ed->second},
                   {"esv_ml", es->second},
                   {"sv_ml", ed->second - es->second},
                   {"ef_percent", 100 * (ed->second - es->second) / ed->second},
                   {"excluded_frames",
                    waived ? std::vector<int>{} : std::vector<int>(skip.begin(), skip.end())}});
    if (waived) out.back()["incomplete_frames_used"] = std::vector<int>(skip.begin(), skip.end());
  }
  return out;
}

std::vector<AgreementRow> ed_es_rows(const std::vector<CaseResult>& results,
                                     const std::string& reference) {
  const json summaries = subject_summaries(results);
  std::map<std::string, std::map<std::string, std::pair<double, double>>>
      by_method;  // method -> subject/variant -> (edv, esv)
  for (const auto& s : summaries)
    by_method[s["method"].get<std::string>()]
             [s["subject"].get<std::string>() + "/" + s["variant"].get<std::string>()] = {
                 s["edv_ml"].get<double>(), s["esv_ml"].get<double>()};
  std::vector<AgreementRow> rows;
  auto row = [&](const std::string& m, const std::string& ref, bool ed) {
    AgreementRow r;
    r.phase = ed ? "ED" : "ES";
    r.method = m;
    r.against = ref;
    std::vector<double> x, y;
    for (const auto& [id, v] : by_method[m]) {
      auto it = by_method[ref].find(id);
      if (it == by_method[ref].end()) continue;
      x.push_back(ed ? v.first : v.second);
      y.push_back(ed ? it->second.first : it->second.second);
    }
    try {
      r.stats = agreement(x, y);
      r.computed = true;
    } catch (const InvalidInputError& e) {
      r.note = e.what();
    }
    rows.push_back(r);
  };
  std::vector<std::string> methods;
  for (const auto& [m, v] : by_method)
    if (m != "truth") methods.push_back(m);
  for (bool ed : {true, false})
    for (const auto& m : methods) {
      if (m != reference && by_method.count(reference)) row(m, reference, ed);
      if (reference != "truth" && by_method.count("truth")) row(m, "truth", ed);
    }
  return rows;
}

std::string ed_es_table(const std::vector<CaseResult>& results, const std::string& reference) {
  std::ostringstream os;
  os << std::fixed;
  const auto rows = ed_es_rows(results, reference);
  // Columns as wide as the longest method name, so long names stay apart.
  int width = 16;
  for (const auto& r : rows) width = std::max(width, static_cast<int>(r.method.size()) + 2);
  os << std::left << std::setw(4) << "" << std::setw(width) << "method" << std::setw(14)
     << "against"
     << "  n   mean +- SD      ref +- SD       r         p  95% CI of r       bias [limits of "
        "agreement]  ICC(3,1)\n";
  for (const auto& r : rows) {
    os << std::left << std::setw(4) << r.phase << std::setw(width) << r.method << std::setw(14)
       << r.against;
    if (!r.computed) {
      os << r.note << "\n";
      continue;
    }
    const auto& a = r.stats;
    char p[32];
    std::snprintf(p, sizeof p, "%.2g", a.pearson.p);
    os << std::right << std::setw(3) << a.n << std::setprecision(1) << std::setw(8) << a.mean_x
       << " +-" << std::setw(5) << a.sd_x << std::setw(8) << a.mean_y << " +-" << std::setw(5)
       << a.sd_y << std::setprecision(3) << std::setw(8) << a.pearson.r << std::setw(10) << p
       << "  [" << a.pearson.ci_low << ", " << a.pearson.ci_high << "]" << std::setprecision(1)
       << std::setw(8) << a.bland_altman.bias << " [" << a.bland_altman.lower_limit << ", "
       << a.bland_altman.upper_limit << "]" << std::setprecision(3) << std::setw(8) << a.icc.icc_3_1
       << "\n";
  }
  return os.str();
}

void write_results(const std::vector<CaseResult>& results, const json& study_json,
                   const fs::path& out_dir) {
  static const std::vector<std::string> columns = {
      "volume_ml",          "truth_ml",         "error_ml",        "error_percent",
      "hausdorff_mm",       "mean_distance_mm", "p95_distance_mm", "distance_bound_mm",
      "share_min_angle_30", "min_angle_deg",    "valid",           "genus",
      "triangles",          "contoured_slices"};
  static const std::vector<std::string> stages = {
      "stack_ms",   "points_ms", "delaunay_ms", "graph_ms",    "maxflow_ms",
      "extract_ms", "smooth_ms", "remesh_ms",   "validity_ms", "total_ms"};
  // Wall times differ from run to run: they go to timings.csv, so that
  // results.csv and results.jsonl are identical for the same study.
  std::ostringstream csv, jsonl, timings;
  timings << "key,method,time_ms,method_ms,command_ms";
  for (const auto& st : stages) timings << "," << st;
  timings << "\n";
  csv << "key,subject,variant,frame,method,status";
  for (const auto& c : columns) csv << "," << c;
  csv << ",error\n";
  for (const auto& c : results) {
    csv << csv_cell(c.key) << "," << csv_cell(c.subject) << "," << csv_cell(c.variant) << ","
        << c.frame << "," << csv_cell(c.method) << "," << c.status;
    for (const auto& col : columns)
      csv << "," << (c.values.contains(col) ? csv_cell(c.values[col]) : "");
    csv << "," << (c.error.empty() ? "" : csv_cell(c.error)) << "\n";
    json j = case_to_json(c);
    for (const char* t : {"time_ms", "method_ms", "command_ms"}) j["values"].erase(t);
    j["values"].erase("stage_ms");
    jsonl << j.dump() << "\n";
    timings << csv_cell(c.key) << "," << csv_cell(c.method) << ","
            << (c.values.contains("time_ms") ? csv_cell(c.values["time_ms"]) : "");
    for (const char* t : {"method_ms", "command_ms"})
      timings << "," << (c.values.contains(t) ? csv_cell(c.values[t]) : "");
    for (const auto& st : stages)
      timings << ","
              << (c.values.contains("stage_ms") && c.values["stage_ms"].contains(st)
                      ? csv_cell(c.values["stage_ms"][st])
                      : "");
    timings << "\n";
  }
  write_file_atomically(out_dir / "timings.csv", timings.str());
  write_file_atomically(out_dir / "results.csv", csv.str());
  write_file_atomically(out_dir / "results.jsonl", jsonl.str());
  write_file_atomically(out_dir / "subjects.json", subject_summaries(results).dump(1) + "\n");
  write_file_atomically(out_dir / "study.json", study_json.dump(1) + "\n");
}

RunSummary run_study(const Study& study, const fs::path& out_dir, const RunOptions& o) {
  if (o.jobs < 1) throw InvalidInputError("--jobs must be >= 1");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw InvalidInputError("--shard I/N needs 0 <= I < N");
  // A run folder belongs to one study: refuse to mix.
  const fs::path study_file = out_dir / "study.json";
  if (fs::exists(study_file)) {
    const json previous = json::parse(read_text_file(study_file));
    if (previous != study.source)
      throw InvalidInputError("'" + out_dir.string() +
                              "' holds results of a different study; use another --out");
  }
  // A run folder belongs to one build: resumed cases of another build would
  // mix two methods' numbers silently.
  if (!o.build_id.empty()) {
    const fs::path build_file = out_dir / "build.json";
    std::string recorded;
    if (fs::exists(build_file)) {
      const json b = json::parse(read_text_file(build_file));
      recorded = b.value("build_id", std::string());
    } else if (fs::exists(out_dir / "cases") && !fs::is_empty(out_dir / "cases")) {
      recorded = "unrecorded";
    }
    if (!recorded.empty() && recorded != o.build_id) {
      if (!o.rerun_stale)
        throw InvalidInputError("'" + out_dir.string() +
                                "' holds cases computed by another rvbench build (" + recorded +
                                ", this one is " + o.build_id +
                                "): their numbers may differ; use another --out, or --rerun-stale "
                                "to compute them again");
      for (const char* name : {"cases", "results.csv", "results.jsonl", "subjects.json",
                               "timings.csv", "report", "work"})
        fs::remove_all(out_dir / name);
    }
  }
  write_file_atomically(study_file, study.source.dump(1) + "\n");
  if (!o.build_id.empty())
    write_file_atomically(out_dir / "build.json", json{{"build_id", o.build_id}}.dump(1) + "\n");
  json cohort = json::array();
  for (const auto& sub : study.subjects)
    cohort.push_back({{"id", sub.id},
                      {"sex", std::string(1, sub.sex)},
                      {"age_years", sub.age_years},
                      {"bsa_m2", sub.bsa_m2},
                      {"rr_ms", sub.rr_ms},
                      {"edv_ml", sub.edv_ml},
                      {"esv_ml", sub.esv_ml}});
  write_file_atomically(out_dir / "cohort.json", cohort.dump(1) + "\n");
  // Enumerate units (frames are known after loading; phantom frames from the motion spec).
  std::vector<Unit> units;
  if (study.has_truth()) {
    for (std::size_t s = 0; s < study.subjects.size(); ++s)
      for (std::size_t v = 0; v < study.variants.size(); ++v)
        for (int f = 0; f < study.variants[v].spec.motion.frames; ++f) {
          Unit u{study.subjects[s].id,
                 study.variants[v].name,
                 static_cast<int>(s),
                 static_cast<int>(v),
                 -1,
                 f};
          units.push_back(u);
        }
  } else {
    for (std::size_t i = 0; i < study.inputs.size(); ++i) {
      const auto set = recon::read_contours(study.inputs[i], study.input_options[i]);
      std::string id = fs::path(study.inputs[i]).filename().string();
      if (id.empty()) id = fs::path(study.inputs[i]).parent_path().filename().string();
      for (const auto& f : set.frames)
        units.push_back(Unit{id, "input", 0, 0, static_cast<int>(i), f.index});
    }
  }
  std::vector<Unit> mine;
  for (std::size_t k = 0; k < units.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(o.shard_count)) == o.shard_index)
      mine.push_back(units[k]);

  SeriesCache cache(study);
  RunSummary summary;
  summary.cases = static_cast<int>(mine.size() * study.methods.size());
  std::atomic<std::size_t> done{0};
  std::atomic<int> ran{0}, skipped{0}, failed{0}, left_out{0}, retried{0};
  std::mutex io;
  const bool tty = o.progress && ::isatty(STDERR_FILENO) != 0;
  // One unit: its case file is written atomically, so a killed run resumes.
  auto run_one = [&](std::size_t k) {
    const Unit& u = mine[k];
    const fs::path file = out_dir / "cases" / u.file();
    std::string status = "skipped (done)";
    const fs::path work_dir = out_dir / "work" / fs::path(u.file()).stem();
    // Resuming with retry_failed: the frame's failed methods run again.
    std::set<std::string> failed_methods;
    json previous;
    if (o.retry_failed && fs::exists(file)) {
      previous = json::parse(read_text_file(file));
      for (const auto& c : previous.at("cases"))
        if (c.value("status", "") != "ok") failed_methods.insert(c.at("method").get<std::string>());
    }
    if (!failed_methods.empty()) {
      const auto entry = cache.get(u, std::span<const Unit>(mine).subspan(k + 1));
      const auto again = run_unit(study, u, *entry, work_dir, failed_methods);
      json j = {{"unit", u.key()}, {"cases", json::array()}};
      for (const auto& c : previous.at("cases")) {
        const std::string method = c.at("method").get<std::string>();
        if (!failed_methods.count(method)) {
          j["cases"].push_back(c);
          continue;
        }
        for (const auto& r : again)
          if (r.method == method) {
            j["cases"].push_back(case_to_json(r));
            if (r.status != "ok") ++failed;
          }
      }
      write_file_atomically(file, j.dump() + "\n");
      retried += static_cast<int>(failed_methods.size());
      status = "retried " + std::to_string(failed_methods.size()) + " failed";
    } else if (fs::exists(file)) {
      ++skipped;
    } else {
      const auto entry = cache.get(u, std::span<const Unit>(mine).subspan(k + 1));
      bool wanted = true;
      if (study.frames == FrameSelection::EdEs && entry->truth)
        wanted = u.frame == entry->truth->ed_frame || u.frame == entry->truth->es_frame;
      if (wanted) {
        const auto cases = run_unit(study, u, *entry, work_dir);
        json j = {{"unit", u.key()}, {"cases", json::array()}};
        for (const auto& c : cases) {
          j["cases"].push_back(case_to_json(c));
          if (c.status != "ok") ++failed;
        }
        write_file_atomically(file, j.dump() + "\n");
        ++ran;
        status = "ok";
      } else {
        ++left_out;
        status = "not an ED/ES frame";
      }
    }
    const std::size_t n = ++done;
    if (!o.progress) return;
    std::lock_guard<std::mutex> lock(io);
    if (tty) {
      const std::size_t w = 40 * n / mine.size();
      std::cerr << "\r[" << std::string(w, '#') << std::string(40 - w, ' ') << "] " << n << "/"
                << mine.size() << std::flush;
    } else {
      std::cerr << "[" << n << "/" << mine.size() << "] " << u.key() << ": " << status << "\n";
    }
  };
  std::exception_ptr fatal;
  try {
    parallel_for(mine.size(), o.jobs, run_one);
  } catch (...) {
    fatal = std::current_exception();
  }
  if (tty) std::cerr << "\n";
  if (fatal) std::rethrow_exception(fatal);
  const int methods = static_cast<int>(study.methods.size());
  summary.left_out = left_out * methods;
  summary.cases -= summary.left_out;
  summary.ran = ran;
  summary.skipped = skipped;
  summary.failed = failed;
  summary.retried = retried;
  write_results(read_case_results(out_dir), study.source, out_dir);
  return summary;
}

void merge_results(const std::vector<fs::path>& run_dirs, const fs::path& out_dir) {
  if (run_dirs.empty()) throw InvalidInputError("merge: no run folders");
  json study;
  std::string build;
  std::map<std::string, CaseResult> all;
  for (const auto& d : run_dirs) {
    const json s = json::parse(read_text_file(d / "study.json"));
    if (study.is_null())
      study = s;
    else if (s != study)
      throw InvalidInputError("merge: '" + d.string() + "' holds a different study");
    // Shards of one study from different builds are not one run.
    std::string b = "unrecorded";
    if (fs::exists(d / "build.json"))
      b = json::parse(read_text_file(d / "build.json")).value("build_id", b);
    if (build.empty())
      build = b;
    else if (b != build)
      throw InvalidInputError("merge: '" + d.string() +
                              "' was computed by another rvbench build (" + b + ", not " + build +
                              ")");
    for (auto& c : read_case_results(d)) all[c.key] = c;
  }
  std::vector<CaseResult> results;
  for (auto& [k, c] : all) results.push_back(c);
  fs::create_directories(out_dir / "cases");
  // Keep the merged folder a complete run folder: copy the case files.
  for (const auto& d : run_dirs)
    for (const auto& e : fs::directory_iterator(d / "cases"))
      if (!fs::equivalent(d, out_dir))
        fs::copy_file(e.path(), out_dir / "cases" / e.path().filename(),
                      fs::copy_options::overwrite_existing);
  write_results(results, study, out_dir);
  if (build != "unrecorded")
    write_file_atomically(out_dir / "build.json", json{{"build_id", build}}.dump(1) + "\n");
}

}  // namespace rvbench::studies
