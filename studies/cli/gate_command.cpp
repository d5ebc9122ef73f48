// rvbench gate
#include <iostream>

#include "commands.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/gate.h"

namespace rvbench::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// Where a baseline's surfaces are kept: FILE.json -> FILE-meshes/.
fs::path meshes_of(const fs::path& baseline) {
  return baseline.parent_path() / (baseline.stem().string() + "-meshes");
}
}  // namespace

void add_gate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "gate",
      "Compare study runs with a committed baseline; exit 1 when a metric moved (see "
      "studies/docs/gate.md)");
  struct Options {
    std::string baseline;
    std::vector<std::string> runs;
    bool update = false, all = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--baseline", o->baseline, "Baseline JSON file")->required();
  cmd->add_option("runs", o->runs, "Study run folders, one per study of the baseline")->required();
  cmd->add_flag("--update", o->update,
                "Rewrite the baseline (and its saved surfaces) from these runs, on purpose");
  cmd->add_flag("--all", o->all, "Print every metric, not only the ones that failed");
  cmd->callback([o] {
    std::vector<json> now;
    std::vector<fs::path> dirs;
    for (const auto& r : o->runs) {
      now.push_back(studies::gate_metrics(r));
      dirs.emplace_back(r);
    }
    if (o->update) {
      const json b = studies::make_baseline(now, dirs, meshes_of(o->baseline));
      write_file_atomically(o->baseline, b.dump(1) + "\n");
      std::cout << "baseline updated: " << o->baseline << "\n";
      return;
    }
    json base;
    try {
      base = json::parse(read_text_file(o->baseline));
    } catch (const json::exception& e) {
      throw InvalidInputError("'" + o->baseline + "': not valid JSON (" + e.what() + ")");
    }
    const auto r = studies::run_gate(base, now, dirs, meshes_of(o->baseline));
    std::cout << r.table(o->all);
    if (!r.passed()) std::exit(1);
  });
}

}  // namespace rvbench::cli
