// rvbench: validation and benchmarking test bench for RV reconstruction.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.h"
#include "recon/allocator.h"
#include "rvbench/errors.h"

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
    return app.exit(e);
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
