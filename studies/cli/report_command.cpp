// rvbench report
#include <iostream>

#include "commands.h"
#include "reports/report.h"

namespace rvbench::cli {

void add_report_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "Write the HTML and Markdown report of a study run folder");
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
    std::cout << "report: " << s.html.string() << " and " << s.markdown.string() << " (" << s.images << " figures"
              << (s.rendered ? "" : "; no display: figures not rendered, run under xvfb-run") << ")\n";
  });
}

}  // namespace rvbench::cli
