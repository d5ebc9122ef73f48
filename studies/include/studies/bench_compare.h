#pragma once
// Comparison of two Google Benchmark JSON files (--benchmark_out=FILE
// --benchmark_out_format=json): per benchmark the old and new time and their
// ratio, so that a speed change is a number, not an impression.
#include <filesystem>
#include <string>
#include <vector>

namespace rvbench::studies {

struct BenchCompareParams {
  /// A benchmark whose new/old time ratio exceeds 1 + threshold is "slower",
  /// below 1 - threshold "faster" (fraction; 0.10 = 10 %). Timings of one
  /// machine vary by a few per cent between runs, hence the default.
  double threshold = 0.10;
  /// Which time to compare: "real" (wall) or "cpu".
  std::string time = "real";
};

struct BenchComparison {
  std::string name;  ///< Benchmark name (aggregate runs: "name" of the median).
  double old_ms = 0, new_ms = 0;
  double ratio = 0;     ///< new / old.
  std::string verdict;  ///< "slower", "faster", "same", "only old", "only new".
};

struct BenchComparisonReport {
  std::string old_context, new_context;  ///< Host, CPUs, MHz, build type, date of each file.
  std::vector<BenchComparison>
      rows;  ///< In the order of the old file, then benchmarks only new has.
  int slower = 0, faster = 0;
  /// The table printed by `rvbench bench compare`.
  std::string table() const;
};

/// Reads both files and compares every benchmark present in either. With
/// repetitions, the "median" aggregate stands for a benchmark; otherwise its
/// single iteration run. Throws InvalidInputError (naming the file) for a
/// file that is not Google Benchmark JSON, and IoError when one cannot be read.
BenchComparisonReport compare_benchmarks(const std::filesystem::path& old_json,
                                         const std::filesystem::path& new_json,
                                         const BenchCompareParams& params = {});

}  // namespace rvbench::studies
