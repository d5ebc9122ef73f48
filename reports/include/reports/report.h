#pragma once
// Reports: a study's results as a self-contained HTML file (every image
// embedded) and a Markdown version beside it.
#include <filesystem>
#include <string>

namespace rvbench::reports {

struct ReportParams {
  /// Output folder; empty = <run_dir>/report.
  std::filesystem::path out_dir;
  /// Re-run one reconstruction (ED of the first phantom subject) to render it
  /// with its distance to truth.
  bool render_model = true;
  std::string version = "unknown", commit = "unknown";
};

struct ReportSummary {
  std::filesystem::path html, markdown;
  int images = 0;
  /// Figures the report would hold but could not render: no display.
  int not_rendered = 0;
  int cases = 0;
  int expected_cases = 0;
};

/// Throws InvalidInputError naming the folder when it holds no study run
/// (no study.json / cases/) or a study of another format version; a partial
/// run gives a report of what is there, saying how much is missing.
ReportSummary write_report(const std::filesystem::path& run_dir, const ReportParams& params = {});

}  // namespace rvbench::reports
