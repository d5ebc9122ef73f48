#pragma once
// Reproducible validation studies: a study file names a cohort, phantom
// family, acquisition and noise (or real inputs), the methods to compare and
// the reference; the runner turns it into one result row per case
// (subject x variant x frame x method).
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "metrics/agreement.h"
#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"
#include "studies/case_result.h"
#include "studies/method.h"
#include "studies/phantom_export.h"

namespace rvbench::studies {

inline constexpr int kStudyFormatVersion = 1;

/// Frames a study runs: every frame, each phantom subject's ED and ES, or
/// the frames a list names ("frames": [0, 12]).
enum class FrameSelection { All, EdEs, List };
/// Frames where surface distances to truth are measured (phantoms only).
enum class SurfaceFrames { EdEs, All, None };

/// One phantom configuration; variants override parts of the base spec.
struct Variant {
  std::string name;
  phantoms::PhantomSpec spec;
  /// "input_format": the series as it reaches the methods. Contours: the
  /// generator's contours as they are; Nifti / Rtstruct: written to the run's
  /// work folder in that format and read back by the clinical readers.
  PhantomFormat input_format = PhantomFormat::Contours;
};

struct Study {
  std::string name;
  std::uint64_t seed = 1;
  std::vector<phantoms::Subject> subjects;  ///< Phantom studies.
  std::vector<Variant> variants;            ///< At least one for phantom studies.
  /// Real-input studies: contour files, biv-me folders or NIfTI label maps.
  std::vector<std::string> inputs;
  /// Per input: how it is read (a label map's label mapping).
  std::vector<recon::InputOptions> input_options;
  std::vector<Method> methods;
  std::string reference = "truth";              ///< "truth" or a method name.
  FrameSelection frames = FrameSelection::All;  ///< "frames": "all", "ed-es" or a list.
  std::vector<int> frame_list;                  ///< FrameSelection::List: the frame indices.
  /// "save_meshes": every surface method's mesh is written to the run
  /// folder's meshes/ (the gate compares real cases' surfaces between builds).
  bool save_meshes = false;
  SurfaceFrames surface_frames =
      SurfaceFrames::EdEs;  ///< "surface_frames": "ed-es", "all" or "none".
  double surface_sample_spacing_mm = 1.0;
  nlohmann::json source;  ///< The study file as read.

  bool has_truth() const { return inputs.empty(); }
};

struct StudyParseOptions {
  /// Build every variant's shape and plan its acquisition, so that a bad
  /// shape or acquisition parameter is caught before any case runs. A shape's
  /// volume integral takes up to a second: the fuzz target turns this off to
  /// stay fast and fuzzes the rest of the file.
  bool build_shapes = true;
};

/// Parses and validates a study; every error (malformed file, unknown key,
/// method kind or reference, unreachable input path, bad phantom parameter)
/// is an InvalidInputError naming `where`, raised before any case runs.
Study parse_study(const nlohmann::json& j, const std::string& where,
                  const std::filesystem::path& base_dir = ".",
                  const StudyParseOptions& options = {});
Study read_study(const std::filesystem::path& path);

struct RunOptions {
  int jobs = 1;
  int shard_index = 0, shard_count = 1;
  bool progress = true;
  /// Identity of the program that computes the cases (the CLI uses a hash
  /// of its own executable). Recorded in `out_dir/build.json`; a folder whose
  /// cases another build computed is refused (their numbers may differ from
  /// this build's), unless rerun_stale. Empty: not checked, not recorded.
  std::string build_id;
  /// The build's configuration (compiler, build type, sanitizers), recorded
  /// beside build_id: the gate refuses runs of another configuration.
  nlohmann::json build_config = nlohmann::json::object();
  /// With a different build_id on record: delete the folder's cases and
  /// results and run everything again.
  bool rerun_stale = false;
  /// Resuming: run again the cases that failed (only those methods of a
  /// frame; the frame's other cases are kept as they are).
  bool retry_failed = false;
};

struct RunSummary {
  /// Cases of this shard's selected frames (frames "ed-es" leaves the
  /// others out; they are counted in left_out, not in cases).
  int cases = 0, ran = 0, skipped = 0, failed = 0, left_out = 0;
  int retried = 0;  ///< Failed cases run again (RunOptions::retry_failed).
};

/// Runs every case not already finished in `out_dir/cases/` (resume), each
/// written atomically as its own file, then writes `results.csv`,
/// `results.jsonl`, `subjects.json` and `study.json` (the study as run).
/// The same study gives the same files for any number of jobs. Throws
/// InvalidInputError before any case runs when the folder holds another
/// study, or cases of another build (see RunOptions::build_id).
RunSummary run_study(const Study& study, const std::filesystem::path& out_dir,
                     const RunOptions& options);

/// Collects the case files of one or more run folders (shards) into
/// out_dir's results files. Throws InvalidInputError when they disagree
/// on the study.
void merge_results(const std::vector<std::filesystem::path>& run_dirs,
                   const std::filesystem::path& out_dir);

/// Reads all case results of a run folder, sorted by key.
std::vector<CaseResult> read_case_results(const std::filesystem::path& run_dir);

/// Writes results.csv, results.jsonl and subjects.json from case results.
void write_results(const std::vector<CaseResult>& results, const nlohmann::json& study_json,
                   const std::filesystem::path& out_dir);

/// Per subject and method: the volume curve, ED and ES frames, SV and EF,
/// with truth beside when known. ED and ES come from the frames that are
/// complete (CaseResult "complete"; the others are "excluded_frames"); with
/// fewer than two complete frames every frame is used and the incomplete
/// ones are listed as "incomplete_frames_used".
nlohmann::json subject_summaries(const std::vector<CaseResult>& results);

/// One row of the ED/ES table: a method against a reference at ED or ES.
struct AgreementRow {
  std::string phase;  ///< "ED" or "ES"
  std::string method, against;
  bool computed = false;
  std::string note;  ///< why not computed
  AgreementResult stats;
  std::vector<double> x, y;  ///< The pairs (method, against), also when too few to compute.
};
std::vector<AgreementRow> ed_es_rows(const std::vector<CaseResult>& results,
                                     const std::string& reference);

/// The paper's ED/ES table: for ED and ES, each method against the
/// reference (and against truth): n, mean and SD, Pearson r with exact p and
/// CI, Bland-Altman bias and limits, ICC(3,1). Plain text.
std::string ed_es_table(const std::vector<CaseResult>& results, const std::string& reference);

}  // namespace rvbench::studies
