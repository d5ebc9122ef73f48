// rvbench gate
#include <iostream>

#include "commands.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/gate.h"

namespace rvbench::cli {
using nlohmann::json;

void add_gate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "gate", "Compare a study run with a committed baseline; exit 1 when a rule fails");
  auto baseline = std::make_shared<std::string>();
  auto dir = std::make_shared<std::string>();
  auto update = std::make_shared<bool>(false);
  cmd->add_option("--baseline", *baseline, "Baseline JSON file")->required();
  cmd->add_option("results", *dir, "Study run folder")->required();
  cmd->add_flag("--update", *update, "Rewrite the baseline from these results (on purpose)");
  cmd->callback([baseline, dir, update] {
    const json now = studies::gate_metrics(*dir);
    if (*update) {
      const json study = json::parse(read_text_file(std::filesystem::path(*dir) / "study.json"));
      write_file_atomically(*baseline,
                            studies::make_baseline(now, study.value("name", "")).dump(1) + "\n");
      std::cout << "baseline updated: " << *baseline << "\n";
      return;
    }
    json base;
    try {
      base = json::parse(read_text_file(*baseline));
    } catch (const json::exception& e) {
      throw InvalidInputError("'" + *baseline + "': not valid JSON (" + e.what() + ")");
    }
    const auto r = studies::run_gate(base, now);
    std::cout << r.table();
    if (!r.passed()) std::exit(1);
  });
}

}  // namespace rvbench::cli
