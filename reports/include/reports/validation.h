#pragma once
// The validation page: accuracy, validity, mesh quality and speed of the
// shipped studies as they stand, generated from their run folders (never
// typed by hand) and stamped with the build that computed them.
#include <filesystem>
#include <string>
#include <vector>

namespace rvbench::reports {

struct ValidationParams {
  std::filesystem::path out_file = "studies/docs/validation.md";
  std::string version = "unknown", commit = "unknown";
};

/// One section per run folder, in the order given: the study's description,
/// case counts, the median wall time per frame and method, the ED/ES
/// agreement table, accuracy and quality per configuration, and per-stage
/// wall times. Written atomically. Throws InvalidInputError naming a folder
/// that holds no study run (see write_report) and for an empty list.
void write_validation_page(const std::vector<std::filesystem::path>& run_dirs,
                           const ValidationParams& params = {});

}  // namespace rvbench::reports
