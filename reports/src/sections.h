#pragma once
// Private to the reports library: the document both outputs are written
// into, a study run as the sections read it, and the sections that the
// report and the validation page share.
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "metrics/agreement.h"
#include "studies/study.h"

namespace rvbench::reports::detail {

/// HTML-escaped text.
std::string esc(const std::string& s);
/// `v` with `digits` decimals.
std::string num(double v, int digits = 1);
/// An exact p value, with "(P<0.0001)" where it is below that.
std::string p_value(double p);

/// A document built twice: HTML (images embedded) and Markdown (images beside it, in `dir`).
struct Doc {
  std::ostringstream html, md;
  std::filesystem::path dir;
  int images = 0;
  int not_rendered = 0;  // figures left out: no display to render them
  /// Added to every heading level (a page that nests the sections under its own headings).
  int level_offset = 0;
  void h(int level, const std::string& text);
  void p(const std::string& text);
  /// Cells are HTML (entities such as &plusmn; are kept in the Markdown too;
  /// a '|' in a cell is escaped there).
  void table(const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows);
  /// An empty `png` writes a note that no display was available.
  void image(const std::string& name, const std::string& caption,
             const std::vector<unsigned char>& png);
};

/// What every section reads: the run's study file, cases and cohort.
struct Run {
  std::filesystem::path dir;
  nlohmann::json study;
  std::vector<studies::CaseResult> results;
  std::string reference;
  nlohmann::json cohort;
};

/// Throws InvalidInputError naming the folder when it holds no study run or
/// a study of another format version, or no finished case.
Run load_run(const std::filesystem::path& run_dir);

/// A phantom variant's slice spacing and contours ("exact", "rasterised",
/// "label map", "RTSTRUCT", with " + noise" when observer noise is on).
struct Configuration {
  double spacing_mm = 0;
  std::string contours;
  std::string family;  ///< The phantom family (not part of the order).
  bool operator<(const Configuration& o) const {
    return std::tie(spacing_mm, contours) < std::tie(o.spacing_mm, o.contours);
  }
};
/// Each variant's configuration, from the study file as run (empty for a
/// real-input study).
std::map<std::string, Configuration> configurations(const nlohmann::json& study);
/// The methods in the order of the study file.
std::vector<std::string> method_order(const Run& run);
/// `v` with `digits` decimals, "-" when not finite.
std::string cell(double v, int digits);

void write_ed_es_table(const std::vector<studies::AgreementRow>& rows, Doc& doc);
void write_accuracy(const Run& run, Doc& doc);
void write_stage_timings(const Run& run, Doc& doc);
/// With more than two methods: each method per slice spacing and contours,
/// the ranking sentence and (with `plots`) two plots against slice spacing.
void write_method_comparison(const Run& run, Doc& doc, bool plots = true);
/// The failed cases with their reasons and the last line of their stderr.
void write_failed_cases(const Run& run, Doc& doc);
/// "Where the error falls": base, mid and apex surface distances per method
/// and configuration, when the cases recorded them (region_distance).
void write_region_errors(const Run& run, Doc& doc);
/// "Volume bias": mean signed volume error with its 95 % confidence
/// interval per method, family, slice spacing and contours (and, for the
/// graph cut, the cut's and the smoothed surface's), and with `plots` the
/// signed error against slice spacing, one line per method.
void write_volume_bias(const Run& run, Doc& doc, bool plots = true);

}  // namespace rvbench::reports::detail
