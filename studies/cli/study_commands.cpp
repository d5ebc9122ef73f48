// rvbench study run | check | merge | table
#include <array>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "commands.h"
#include "rvbench/errors.h"
#include "studies/study.h"

namespace rvbench::cli {
namespace fs = std::filesystem;

namespace {
// The running program's identity: its version and a 64-bit FNV-1a hash of
// its executable. Two builds of different code differ; rebuilding the same
// code gives the same bytes here (no timestamps are compiled in).
std::string program_build_id() {
  std::ifstream in("/proc/self/exe", std::ios::binary);
  if (!in) return std::string(version()) + "-unhashed";
  std::uint64_t h = 1469598103934665603ULL;
  std::array<char, 1 << 16> buf{};
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    for (std::size_t i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ULL;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return std::string(version()) + "-" + hex;
}
// rvbench study check FILE...: parse and validate without running.
void add_study_check(CLI::App& cmd) {
  auto* check = cmd.add_subcommand(
      "check", "Parse and validate study files (shapes built, inputs found) without running them");
  auto files = std::make_shared<std::vector<std::string>>();
  check->add_option("files", *files, "Study JSON files")->required();
  check->callback([files] {
    for (const auto& f : *files) {
      const auto study = studies::read_study(f);
      std::cout << f << ": study " << study.name << ", "
                << (study.has_truth() ? std::to_string(study.subjects.size()) + " subjects x " +
                                            std::to_string(study.variants.size()) + " variants"
                                      : std::to_string(study.inputs.size()) + " inputs")
                << ", " << study.methods.size() << " methods: ok\n";
    }
  });
}
}  // namespace

void add_study_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("study", "Run reproducible validation studies");
  cmd->require_subcommand(1);
  add_study_check(*cmd);
  {
    auto* run = cmd->add_subcommand("run", "Run every case of a study file (resumes a killed run)");
    struct Options {
      std::string file, out, shard;
      int jobs = 1;
      bool quiet = false, rerun_stale = false, retry_failed = false;
    };
    auto o = std::make_shared<Options>();
    run->add_option("file", o->file, "Study JSON file (see studies/docs/study-format.md)")
        ->required();
    run->add_flag("--rerun-stale", o->rerun_stale,
                  "When the folder holds cases computed by another rvbench build, delete them and "
                  "run everything again "
                  "(default: refuse)");
    run->add_flag("--retry-failed", o->retry_failed,
                  "Resuming: run the failed cases again (default: keep them as failed)");
    run->add_option("--out", o->out, "Run folder")->required();
    run->add_option("--jobs,-j", o->jobs, "Cases run in parallel");
    run->add_option("--shard", o->shard,
                    "Run only shard I of N, as I/N (0-based), e.g. for a Slurm array");
    run->add_flag("--quiet", o->quiet, "No progress output");
    run->callback([o] {
      const auto study = studies::read_study(o->file);
      studies::RunOptions ro;
      ro.jobs = o->jobs;
      ro.progress = !o->quiet;
      ro.build_id = program_build_id();
      ro.build_config = build_configuration();
      ro.rerun_stale = o->rerun_stale;
      ro.retry_failed = o->retry_failed;
      if (!o->shard.empty()) {
        const auto slash = o->shard.find('/');
        try {
          if (slash == std::string::npos) throw std::invalid_argument("x");
          ro.shard_index = std::stoi(o->shard.substr(0, slash));
          ro.shard_count = std::stoi(o->shard.substr(slash + 1));
        } catch (const std::exception&) {
          throw InvalidInputError("--shard must look like I/N, e.g. 0/4");
        }
      }
      const auto s = studies::run_study(study, o->out, ro);
      std::cout << "study " << study.name << ": " << s.cases << " cases, "
                << s.ran * static_cast<int>(study.methods.size()) << " run now, "
                << s.skipped * static_cast<int>(study.methods.size()) << " already done, "
                << s.failed << " failed";
      if (s.retried > 0) std::cout << " (" << s.retried << " failed cases run again)";
      if (s.left_out > 0)
        std::cout << " (" << s.left_out << " cases of frames other than ED and ES left out)";
      std::cout << " -> " << o->out << "/results.csv\n";
      if (ro.shard_count == 1)
        std::cout << studies::ed_es_table(studies::read_case_results(o->out), study.reference);
    });
  }
  {
    auto* merge = cmd->add_subcommand("merge", "Merge the run folders of several shards into one");
    auto dirs = std::make_shared<std::vector<std::string>>();
    auto out = std::make_shared<std::string>();
    merge->add_option("folders", *dirs, "Shard run folders")->required();
    merge->add_option("--out", *out, "Merged run folder")->required();
    merge->callback([dirs, out] {
      std::vector<fs::path> paths(dirs->begin(), dirs->end());
      studies::merge_results(paths, *out);
      std::cout << "merged " << paths.size() << " folders -> " << *out << "/results.csv\n";
    });
  }
  {
    auto* table = cmd->add_subcommand("table", "Print the ED/ES agreement table of a run folder");
    auto dir = std::make_shared<std::string>();
    auto ref = std::make_shared<std::string>("truth");
    table->add_option("folder", *dir, "Run folder")->required();
    table->add_option("--reference", *ref, "Reference method or truth");
    table->callback(
        [dir, ref] { std::cout << studies::ed_es_table(studies::read_case_results(*dir), *ref); });
  }
}

}  // namespace rvbench::cli
