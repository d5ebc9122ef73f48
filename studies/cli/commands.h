#pragma once
// Subcommands of the rvbench program. Each add_* registers its options and
// a callback that runs it; failures surface as exceptions to main().
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace rvbench::cli {

void add_phantom_command(CLI::App& app);
void add_recon_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_measure_command(CLI::App& app);
void add_agree_command(CLI::App& app);
void add_study_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_validation_command(CLI::App& app);
void add_gate_command(CLI::App& app);
void add_bench_command(CLI::App& app);

/// The program's version and the git commit it was configured at.
const char* version();
const char* git_commit();
/// Compiler, build type and sanitizers: runs of one configuration give the
/// same numbers to the last digit (studies record it; the gate checks it).
nlohmann::json build_configuration();

}  // namespace rvbench::cli
