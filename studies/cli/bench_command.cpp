// rvbench bench compare
#include <iostream>

#include "commands.h"
#include "studies/bench_compare.h"

namespace rvbench::cli {

void add_bench_command(CLI::App& app) {
  auto* bench =
      app.add_subcommand("bench", "Benchmark tools (the programs are build/tests/bench_*)");
  bench->require_subcommand(1);
  auto* cmd = bench->add_subcommand("compare",
                                    "Compare two Google Benchmark JSON files "
                                    "(--benchmark_out_format=json): new/old time per benchmark");
  auto old_file = std::make_shared<std::string>();
  auto new_file = std::make_shared<std::string>();
  auto params = std::make_shared<studies::BenchCompareParams>();
  auto fail = std::make_shared<bool>(false);
  cmd->add_option("old", *old_file, "Benchmark JSON before the change")->required();
  cmd->add_option("new", *new_file, "Benchmark JSON after the change")->required();
  cmd->add_option("--threshold", params->threshold,
                  "Ratio beyond 1 +/- this counts as slower/faster (default 0.10)");
  cmd->add_option("--time", params->time, "Compare \"real\" (wall, default) or \"cpu\" time");
  cmd->add_flag("--fail-on-slower", *fail, "Exit 1 when any benchmark is slower");
  cmd->callback([old_file, new_file, params, fail] {
    const auto r = studies::compare_benchmarks(*old_file, *new_file, *params);
    std::cout << r.table();
    if (*fail && r.slower > 0) std::exit(1);
  });
}

}  // namespace rvbench::cli
