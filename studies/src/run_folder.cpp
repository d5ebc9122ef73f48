// A study run folder: its identity checks (one study, one build), the units
// of this shard, the case files written one unit at a time (resume, retry),
// progress, and the merge of shard folders.
#include <unistd.h>

#include <atomic>
#include <iostream>
#include <map>
#include <mutex>

#include "recon/contours/contour_io.h"
#include "run_unit.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "series_cache.h"
#include "studies/parallel_for.h"
#include "studies/study.h"

namespace rvbench::studies {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The folder's recorded build, "unrecorded" when its cases predate the
// record, empty when it holds no cases.
std::string recorded_build(const fs::path& out_dir) {
  const fs::path build_file = out_dir / "build.json";
  if (fs::exists(build_file))
    return json::parse(read_text_file(build_file)).value("build_id", std::string());
  if (fs::exists(out_dir / "cases") && !fs::is_empty(out_dir / "cases")) return "unrecorded";
  return "";
}

// A run folder belongs to one study and one build: resumed cases of another
// would mix two methods' numbers silently. Throws InvalidInputError, or with
// rerun_stale clears the other build's cases.
void claim_run_folder(const Study& study, const fs::path& out_dir, const RunOptions& o) {
  const fs::path study_file = out_dir / "study.json";
  if (fs::exists(study_file) && json::parse(read_text_file(study_file)) != study.source)
    throw InvalidInputError("'" + out_dir.string() +
                            "' holds results of a different study; use another --out");
  if (!o.build_id.empty()) {
    const std::string recorded = recorded_build(out_dir);
    if (!recorded.empty() && recorded != o.build_id) {
      if (!o.rerun_stale)
        throw InvalidInputError("'" + out_dir.string() +
                                "' holds cases computed by another rvbench build (" + recorded +
                                ", this one is " + o.build_id +
                                "): their numbers may differ; use another --out, or --rerun-stale "
                                "to compute them again");
      for (const char* name : {"cases", "results.csv", "results.jsonl", "subjects.json",
                               "timings.csv", "report", "work", "meshes"})
        fs::remove_all(out_dir / name);
    }
  }
  write_file_atomically(study_file, study.source.dump(1) + "\n");
  if (!o.build_id.empty())
    write_file_atomically(out_dir / "build.json",
                          json{{"build_id", o.build_id}, {"build", o.build_config}}.dump(1) + "\n");
}

void write_cohort(const Study& study, const fs::path& out_dir) {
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
}

// Every unit of the study (phantom frames from the motion spec, input frames
// from the files), then this shard's share.
std::vector<Unit> shard_units(const Study& study, const RunOptions& o) {
  std::vector<Unit> units;
  if (study.has_truth()) {
    for (std::size_t s = 0; s < study.subjects.size(); ++s)
      for (std::size_t v = 0; v < study.variants.size(); ++v)
        for (int f = 0; f < study.variants[v].spec.motion.frames; ++f)
          units.push_back(Unit{study.subjects[s].id, study.variants[v].name, static_cast<int>(s),
                               static_cast<int>(v), -1, f});
  } else {
    for (std::size_t i = 0; i < study.inputs.size(); ++i) {
      const auto set = recon::read_contours(study.inputs[i], study.input_options[i]);
      std::string id = fs::path(study.inputs[i]).filename().string();
      if (id.empty()) id = fs::path(study.inputs[i]).parent_path().filename().string();
      for (const auto& f : set.frames)
        units.push_back(Unit{id, "input", 0, 0, static_cast<int>(i), f.index});
    }
  }
  if (study.frames == FrameSelection::List)
    std::erase_if(units, [&](const Unit& u) {
      return std::find(study.frame_list.begin(), study.frame_list.end(), u.frame) ==
             study.frame_list.end();
    });
  std::vector<Unit> mine;
  for (std::size_t k = 0; k < units.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(o.shard_count)) == o.shard_index)
      mine.push_back(units[k]);
  return mine;
}

json unit_file(const Unit& u, const std::vector<json>& cases) {
  json j = {{"unit", u.key()}, {"cases", json::array()}};
  for (const auto& c : cases) j["cases"].push_back(c);
  return j;
}

// Runs this shard's units, `jobs` at a time, each unit's cases written
// atomically as one file so that a killed run resumes where it stopped.
class ShardRun {
 public:
  ShardRun(const Study& study, const fs::path& out_dir, const RunOptions& o,
           std::vector<Unit> units)
      : study_(study),
        out_dir_(out_dir),
        o_(o),
        units_(std::move(units)),
        cache_(study, out_dir / "work") {}

  RunSummary run() {
    tty_ = o_.progress && ::isatty(STDERR_FILENO) != 0;
    std::exception_ptr fatal;
    try {
      parallel_for(units_.size(), o_.jobs, [this](std::size_t k) { run_one(k); });
    } catch (...) {
      fatal = std::current_exception();
    }
    if (tty_) std::cerr << "\n";
    if (fatal) std::rethrow_exception(fatal);
    const int methods = static_cast<int>(study_.methods.size());
    RunSummary s;
    s.left_out = left_out_ * methods;
    s.cases = static_cast<int>(units_.size()) * methods - s.left_out;
    s.ran = ran_;
    s.skipped = skipped_;
    s.failed = failed_;
    s.retried = retried_;
    return s;
  }

 private:
  void run_one(std::size_t k) {
    const Unit& u = units_[k];
    const fs::path file = out_dir_ / "cases" / u.file();
    std::string status = "skipped (done)";
    std::set<std::string> failed_methods;
    json previous;
    if (o_.retry_failed && fs::exists(file)) {
      previous = json::parse(read_text_file(file));
      for (const auto& c : previous.at("cases"))
        if (c.value("status", "") != "ok") failed_methods.insert(c.at("method").get<std::string>());
    }
    if (!failed_methods.empty()) {
      retry(k, file, previous, failed_methods);
      status = "retried " + std::to_string(failed_methods.size()) + " failed";
    } else if (fs::exists(file)) {
      // Done before: its failed cases still count, and say so.
      ++skipped_;
      std::vector<std::string> failed;
      const json done = json::parse(read_text_file(file));
      for (const auto& c : done.at("cases"))
        if (c.value("status", "") != "ok") failed.push_back(c.at("method").get<std::string>());
      failed_ += static_cast<int>(failed.size());
      if (!failed.empty()) status = "skipped (done; " + failed_list(failed) + ")";
    } else {
      status = run_new(k, file);
    }
    report_progress(u, status);
  }

  fs::path work_dir(const Unit& u) const { return out_dir_ / "work" / fs::path(u.file()).stem(); }
  fs::path mesh_dir() const { return study_.save_meshes ? out_dir_ / "meshes" : fs::path(); }

  std::string run_new(std::size_t k, const fs::path& file) {
    const Unit& u = units_[k];
    const auto entry = cache_.get(u, std::span<const Unit>(units_).subspan(k + 1));
    if (study_.frames == FrameSelection::EdEs && entry->truth &&
        u.frame != entry->truth->ed_frame && u.frame != entry->truth->es_frame) {
      ++left_out_;
      return "not an ED/ES frame";
    }
    std::vector<json> cases;
    std::vector<std::string> failed;
    for (const auto& c : run_unit(study_, u, *entry, work_dir(u), mesh_dir())) {
      cases.push_back(c);
      if (!c.ok()) failed.push_back(c.method);
    }
    failed_ += static_cast<int>(failed.size());
    write_file_atomically(file, unit_file(u, cases).dump() + "\n");
    ++ran_;
    return failed.empty() ? "ok" : failed_list(failed);
  }

  // "graph-cut failed", "a, b failed".
  static std::string failed_list(const std::vector<std::string>& methods) {
    std::string s;
    for (const auto& m : methods) s += (s.empty() ? "" : ", ") + m;
    return s + " failed";
  }

  // The frame's failed methods run again; its other cases are kept as they are.
  void retry(std::size_t k, const fs::path& file, const json& previous,
             const std::set<std::string>& failed_methods) {
    const Unit& u = units_[k];
    const auto entry = cache_.get(u, std::span<const Unit>(units_).subspan(k + 1));
    const auto again = run_unit(study_, u, *entry, work_dir(u), mesh_dir(), failed_methods);
    std::vector<json> cases;
    for (const auto& c : previous.at("cases")) {
      const std::string method = c.at("method").get<std::string>();
      if (!failed_methods.count(method)) {
        cases.push_back(c);
        continue;
      }
      for (const auto& r : again)
        if (r.method == method) {
          cases.push_back(r);
          if (!r.ok()) ++failed_;
        }
    }
    write_file_atomically(file, unit_file(u, cases).dump() + "\n");
    retried_ += static_cast<int>(failed_methods.size());
  }

  void report_progress(const Unit& u, const std::string& status) {
    const std::size_t n = ++done_;
    if (!o_.progress) return;
    std::lock_guard<std::mutex> lock(io_);
    if (tty_) {
      const std::size_t w = 40 * n / units_.size();
      std::cerr << "\r[" << std::string(w, '#') << std::string(40 - w, ' ') << "] " << n << "/"
                << units_.size() << std::flush;
    } else {
      std::cerr << "[" << n << "/" << units_.size() << "] " << u.key() << ": " << status << "\n";
    }
  }

  const Study& study_;
  const fs::path out_dir_;
  const RunOptions& o_;
  const std::vector<Unit> units_;
  SeriesCache cache_;
  bool tty_ = false;
  std::atomic<std::size_t> done_{0};
  std::atomic<int> ran_{0}, skipped_{0}, failed_{0}, left_out_{0}, retried_{0};
  std::mutex io_;
};

// The build record of a shard folder ({"build_id": "unrecorded"} without one).
json shard_build(const fs::path& d) {
  if (!fs::exists(d / "build.json")) return json{{"build_id", "unrecorded"}};
  json b = json::parse(read_text_file(d / "build.json"));
  if (!b.contains("build_id")) b["build_id"] = "unrecorded";
  return b;
}

// A shard's case files (and saved meshes) into the merged folder.
void copy_shard(const fs::path& d, const fs::path& out_dir) {
  if (fs::equivalent(d, out_dir)) return;
  for (const char* sub : {"cases", "meshes"}) {
    if (!fs::is_directory(d / sub)) continue;
    fs::create_directories(out_dir / sub);
    for (const auto& e : fs::directory_iterator(d / sub))
      fs::copy_file(e.path(), out_dir / sub / e.path().filename(),
                    fs::copy_options::overwrite_existing);
  }
}

}  // namespace

RunSummary run_study(const Study& study, const fs::path& out_dir, const RunOptions& o) {
  if (o.jobs < 1) throw InvalidInputError("--jobs must be >= 1");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw InvalidInputError("--shard I/N needs 0 <= I < N");
  claim_run_folder(study, out_dir, o);
  write_cohort(study, out_dir);
  ShardRun shard(study, out_dir, o, shard_units(study, o));
  const RunSummary summary = shard.run();
  write_results(read_case_results(out_dir), study.source, out_dir);
  return summary;
}

void merge_results(const std::vector<fs::path>& run_dirs, const fs::path& out_dir) {
  if (run_dirs.empty()) throw InvalidInputError("merge: no run folders");
  json study, build;
  std::map<std::string, CaseResult> all;
  for (const auto& d : run_dirs) {
    const json s = json::parse(read_text_file(d / "study.json"));
    if (study.is_null())
      study = s;
    else if (s != study)
      throw InvalidInputError("merge: '" + d.string() + "' holds a different study");
    // Shards of one study from different builds are not one run.
    const json b = shard_build(d);
    if (build.is_null())
      build = b;
    else if (b != build)
      throw InvalidInputError(
          "merge: '" + d.string() + "' was computed by another rvbench build (" +
          b["build_id"].get<std::string>() + ", not " + build["build_id"].get<std::string>() + ")");
    for (auto& c : read_case_results(d)) all[c.key] = c;
  }
  std::vector<CaseResult> results;
  for (auto& [k, c] : all) results.push_back(c);
  fs::create_directories(out_dir / "cases");
  // Keep the merged folder a complete run folder: copy the case files.
  for (const auto& d : run_dirs) copy_shard(d, out_dir);
  write_results(results, study, out_dir);
  if (build["build_id"] != "unrecorded")
    write_file_atomically(out_dir / "build.json", build.dump(1) + "\n");
}

}  // namespace rvbench::studies
