// rvbench: validation and benchmarking test bench for RV reconstruction.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "recon/allocator.h"
#include "rvbench/errors.h"

namespace {

// Levenshtein distance, for "did you mean".
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The deepest subcommand the command line names (a failed parse leaves
// none marked as parsed).
const CLI::App* active_command(const CLI::App& app, int argc, char** argv) {
  const CLI::App* cmd = &app;
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] == '-') continue;
    for (const CLI::App* sub : cmd->get_subcommands({}))
      if (sub->check_name(argv[i])) {
        cmd = sub;
        break;
      }
  }
  return cmd;
}

// "did you mean --out?" for each --option of the command line that the
// active command does not know and that is close to one it does (either a
// prefix of the other, or at most two edits away).
std::string suggestions(const CLI::App& app, int argc, char** argv) {
  const CLI::App* cmd = active_command(app, argc, argv);
  std::vector<std::string> names;
  for (const CLI::App* c = cmd; c; c = c->get_parent())
    for (const CLI::Option* o : c->get_options())
      for (const auto& n : o->get_lnames()) names.push_back("--" + n);
  std::string out;
  for (int i = 1; i < argc; ++i) {
    const std::string w = argv[i];
    if (w == "--") break;
    if (w.rfind("--", 0) != 0) continue;
    const std::string flag = w.substr(0, w.find('='));
    if (std::find(names.begin(), names.end(), flag) != names.end()) continue;
    std::string best;
    std::size_t best_d = 3;
    for (const auto& n : names) {
      const bool prefix = n.rfind(flag, 0) == 0 || flag.rfind(n, 0) == 0;
      const std::size_t d = prefix ? 1 : edit_distance(flag, n);
      if (d < best_d) best_d = d, best = n;
    }
    if (!best.empty()) out += "rvbench: " + flag + ": did you mean " + best + "?\n";
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  rvbench::recon::retain_freed_memory();  // frames reuse each other's memory (recon, study)
  CLI::App app{
      "rvbench: validation and benchmarking test bench for right-ventricle reconstruction from "
      "cardiac MR contours"};
  app.set_version_flag("--version", std::string("rvbench ") + rvbench::cli::version() + " (" +
                                        rvbench::cli::git_commit() + ")");
  app.require_subcommand(1);
  rvbench::cli::add_phantom_command(app);
  rvbench::cli::add_recon_command(app);
  rvbench::cli::add_convert_command(app);
  rvbench::cli::add_measure_command(app);
  rvbench::cli::add_agree_command(app);
  rvbench::cli::add_study_command(app);
  rvbench::cli::add_report_command(app);
  rvbench::cli::add_validation_command(app);
  rvbench::cli::add_gate_command(app);
  rvbench::cli::add_bench_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other parse error is invalid input
    // (exit 2, as the README's exit codes say), with a suggestion for a
    // mistyped option.
    const int code = app.exit(e);
    if (code == 0) return 0;
    std::cerr << suggestions(app, argc, argv);
    return 2;
  } catch (const rvbench::InvalidInputError& e) {
    std::cerr << "rvbench: invalid input: " << e.what() << "\n";
    return 2;
  } catch (const rvbench::IoError& e) {
    std::cerr << "rvbench: I/O error: " << e.what() << "\n";
    return 3;
  } catch (const rvbench::AlgorithmError& e) {
    std::cerr << "rvbench: failed: " << e.what() << "\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "rvbench: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
