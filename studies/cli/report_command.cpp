// rvbench report
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "commands.h"
#include "reports/report.h"
#include "reports/validation.h"

namespace rvbench::cli {

void add_report_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("report", "Write the HTML and Markdown report of a study run folder");
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto no_render = std::make_shared<bool>(false);
  cmd->add_option("folder", *dir, "Study run folder (from rvbench study run)")->required();
  cmd->add_option("--out", *out, "Report folder (default: FOLDER/report)");
  cmd->add_flag("--no-model", *no_render, "Do not re-run a reconstruction to render the model");
  cmd->callback([dir, out, no_render] {
    reports::ReportParams p;
    p.out_dir = *out;
    p.render_model = !*no_render;
    p.version = version();
    p.commit = git_commit();
    const auto s = reports::write_report(*dir, p);
    std::cout << "report: " << s.html.string() << " and " << s.markdown.string() << " (" << s.images
              << " figures"
              << (s.not_rendered == 0 ? ""
                                      : "; " + std::to_string(s.not_rendered) +
                                            " not rendered: no display, run under xvfb-run")
              << ")\n";
  });
}

void add_validation_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "validation",
      "Write the validation page (Markdown) from the run folders of the shipped studies");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>("studies/docs/validation.md");
  cmd->add_option("folders", *dirs, "Study run folders, in the order the page lists them")
      ->required();
  cmd->add_option("--out", *out, "Page to write (default: studies/docs/validation.md)");
  cmd->callback([dirs, out] {
    reports::ValidationParams p;
    p.out_file = *out;
    p.version = version();
    p.commit = git_commit();
    reports::write_validation_page(std::vector<std::filesystem::path>(dirs->begin(), dirs->end()),
                                   p);
    std::cout << "validation page: " << *out << " (" << dirs->size() << " studies)\n";
  });
}

}  // namespace rvbench::cli
