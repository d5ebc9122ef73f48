#include "sections.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>

#include "reports/plots.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/study.h"

namespace rvbench::reports::detail {
namespace fs = std::filesystem;
using nlohmann::json;
using studies::CaseResult;

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

std::string num(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

std::string p_value(double p) {
  std::ostringstream os;
  os << std::setprecision(3) << p;
  return os.str() + (p < 1e-4 ? " (P&lt;0.0001)" : "");
}

void Doc::h(int level, const std::string& text) {
  level += level_offset;
  html << "<h" << level << ">" << esc(text) << "</h" << level << ">\n";
  md << std::string(static_cast<std::size_t>(level), '#') << " " << text << "\n\n";
}
void Doc::p(const std::string& text) {
  html << "<p>" << esc(text) << "</p>\n";
  md << text << "\n\n";
}
void Doc::table(const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows) {
  // A '|' in a Markdown cell is escaped (built by appending: g++ 12 warns
  // falsely, -Wrestrict, on an insert into the string).
  auto cell = [](const std::string& s) {
    std::string out;
    for (char c : s) {
      if (c == '|') out += '\\';
      out += c;
    }
    return out;
  };
  html << "<table><tr>";
  for (const auto& c : header) html << "<th>" << c << "</th>";
  html << "</tr>\n";
  for (const auto& r : rows) {
    html << "<tr>";
    for (const auto& c : r) html << "<td>" << c << "</td>";
    html << "</tr>\n";
  }
  html << "</table>\n";
  md << "|";
  for (const auto& c : header) md << " " << cell(c) << " |";
  md << "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& r : rows) {
    md << "|";
    for (const auto& c : r) md << " " << cell(c) << " |";
    md << "\n";
  }
  md << "\n";
}
void Doc::image(const std::string& name, const std::string& caption,
                const std::vector<unsigned char>& png) {
  if (png.empty()) {
    const std::string note =
        "[" + caption + ": not rendered, no display available; run under xvfb-run]";
    html << "<p class=\"missing\">" << esc(note) << "</p>\n";
    md << note << "\n\n";
    ++not_rendered;
    return;
  }
  ++images;
  html << "<figure><img alt=\"" << esc(caption) << "\" src=\"data:image/png;base64," << base64(png)
       << "\"/><figcaption>" << esc(caption) << "</figcaption></figure>\n";
  write_atomically_with(dir / (name + ".png"), [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    if (!out) throw IoError("cannot write '" + (dir / (name + ".png")).string() + "'");
  });
  md << "![" << caption << "](" << name << ".png)\n\n";
}

Run load_run(const fs::path& run_dir) {
  Run run;
  run.dir = run_dir;
  if (!fs::exists(run_dir / "study.json"))
    throw InvalidInputError(
        "'" + run_dir.string() +
        "' is not a study run folder (no study.json); run 'rvbench study run' first");
  try {
    run.study = json::parse(read_text_file(run_dir / "study.json"));
  } catch (const json::exception& e) {
    throw InvalidInputError("'" + (run_dir / "study.json").string() + "': unreadable (" + e.what() +
                            ")");
  }
  if (run.study.value("version", 0) != studies::kStudyFormatVersion)
    throw InvalidInputError("'" + run_dir.string() + "': results of study format version " +
                            std::to_string(run.study.value("version", 0)) +
                            "; this build reports version " +
                            std::to_string(studies::kStudyFormatVersion) + " (rerun the study)");
  run.results = studies::read_case_results(run_dir);
  if (run.results.empty())
    throw InvalidInputError("'" + run_dir.string() + "': no finished cases yet");
  run.reference = run.study.value("reference", "truth");
  run.cohort = fs::exists(run_dir / "cohort.json")
                   ? json::parse(read_text_file(run_dir / "cohort.json"))
                   : json::array();
  return run;
}

// ED/ES correlation table.
void write_ed_es_table(const std::vector<studies::AgreementRow>& rows, Doc& doc) {
  if (!rows.empty()) {
    doc.h(2, "End-diastolic and end-systolic volumes");
    std::vector<std::vector<std::string>> t;
    for (const auto& r : rows) {
      if (!r.computed) {
        // Too few pairs: their number and means, and why nothing else.
        const bool any = !r.x.empty();
        t.push_back({r.phase, r.method, r.against, std::to_string(r.x.size()),
                     any ? num(mean(r.x)) : "", any ? num(mean(r.y)) : "", r.note, "", "", "", ""});
        continue;
      }
      const auto& a = r.stats;
      t.push_back({r.phase, r.method, r.against, std::to_string(a.n),
                   num(a.mean_x) + " &plusmn; " + num(a.sd_x),
                   num(a.mean_y) + " &plusmn; " + num(a.sd_y), num(a.pearson.r, 3),
                   p_value(a.pearson.p),
                   std::string("[")
                       .append(num(a.pearson.ci_low, 3))
                       .append(", ")
                       .append(num(a.pearson.ci_high, 3))
                       .append("]"),  // not "[" + ...: g++ 12's -Wrestrict false positive
                   num(a.bland_altman.bias) + " [" + num(a.bland_altman.lower_limit) + ", " +
                       num(a.bland_altman.upper_limit) + "]",
                   num(a.icc.icc_3_1, 3)});
    }
    doc.table({"", "method (mL)", "against (mL)", "n", "method mean &plusmn; SD",
               "reference mean &plusmn; SD", "Pearson r", "exact p", "95 % CI of r",
               "Bland-Altman bias [95 % limits]", "ICC(3,1)"},
              t);
    doc.p(
        "p values are exact two-sided values from Student's t with n - 2 degrees of freedom; "
        "\"P<0.0001\" appears only where p is below it. With n = 10, r = 0.89 gives p of about "
        "6e-4.");
  }
}

// Accuracy per variant and method (phantom studies).
void write_accuracy(const Run& run, Doc& doc) {
  const auto& results = run.results;
  std::map<std::pair<std::string, std::string>, std::vector<const CaseResult*>> groups;
  for (const auto& c : results) groups[{c.variant, c.method}].push_back(&c);
  std::vector<std::vector<std::string>> t;
  for (const auto& [k, cs] : groups) {
    double abs_err = 0, err = 0, haus = 0, meand = 0, share30 = 0;
    int n = 0, nd = 0, nq = 0, valid = 0, ok = 0, ng = 0, sphere = 0;
    for (const auto* c : cs) {
      if (!c->ok()) continue;
      ++ok;
      if (c->truth && std::isfinite(c->truth->error_percent)) {
        abs_err += std::abs(c->truth->error_percent);
        err += c->truth->error_percent;
        ++n;
      }
      if (c->surface && std::isfinite(c->surface->hausdorff_mm)) {
        haus += c->surface->hausdorff_mm;
        meand += c->surface->mean_mm;
        ++nd;
      }
      if (c->mesh && std::isfinite(c->mesh->share_min_angle_30)) {
        share30 += c->mesh->share_min_angle_30;
        ++nq;
      }
      if (c->mesh) {  // a volume-only method has no surface: "-", as in the other tables
        ++ng;
        valid += c->mesh->valid ? 1 : 0;
        sphere += c->mesh->genus == 0 ? 1 : 0;
      }
    }
    t.push_back({k.first, k.second, std::to_string(cs.size()),
                 std::to_string(static_cast<int>(cs.size()) - ok), n ? num(err / n, 2) : "-",
                 n ? num(abs_err / n, 2) : "-", nd ? num(haus / nd, 2) : "-",
                 nd ? num(meand / nd, 2) : "-", ng ? num(100.0 * valid / ng, 1) : "-",
                 ng ? num(100.0 * sphere / ng, 1) : "-", nq ? num(100 * share30 / nq, 1) : "-"});
  }
  doc.h(2, "Accuracy, validity and mesh quality per configuration");
  doc.table(
      {"variant", "method", "cases", "failed", "mean error %", "mean |error| %",
       "mean Hausdorff mm", "mean distance mm", "valid %", "genus 0 %", "triangles >= 30 deg %"},
      t);
}

// Timings.
void write_stage_timings(const Run& run, Doc& doc) {
  const auto& results = run.results;
  std::map<std::string, std::map<std::string, std::pair<double, int>>> t;
  for (const auto& c : results) {
    if (!c.stage_ms) continue;
    const json stages = *c.stage_ms;
    for (const auto& [k, v] : stages.items()) {
      auto& a = t[c.method][k];
      a.first += v.get<double>();
      a.second++;
    }
  }
  if (!t.empty()) {
    doc.h(2, "Per-stage wall time (mean per frame, ms)");
    std::vector<std::string> header = {"method"};
    for (const auto& [k, v] : t.begin()->second) header.push_back(k);
    std::vector<std::vector<std::string>> tr;
    for (const auto& [m, stages] : t) {
      std::vector<std::string> row = {m};
      for (const auto& [k, v] : stages) row.push_back(num(v.first / v.second, 1));
      tr.push_back(row);
    }
    doc.table(header, tr);
  }
}

}  // namespace rvbench::reports::detail
