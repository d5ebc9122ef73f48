#include "reports/report.h"

#include <CGAL/version.h>
#include <sys/utsname.h>
#include <vtkVersionMacros.h>

#include <boost/version.hpp>
#include <chrono>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "metrics/distance.h"
#include "recon/reconstruct.h"
#include "reports/plots.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "sections.h"
#include "studies/study.h"

namespace rvbench::reports {
namespace fs = std::filesystem;
using nlohmann::json;
using studies::CaseResult;
using namespace detail;

namespace {

std::string fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

// How many cases there are, how many failed, and whether the run is partial.
void write_completeness(const Run& run, Doc& doc, ReportSummary& summary) {
  const json& study_json = run.study;
  const auto& results = run.results;
  const std::string& reference = run.reference;
  const json& cohort = run.cohort;
  std::set<std::string> methods, units;
  for (const auto& c : results) {
    methods.insert(c.method);
    units.insert(c.subject + "/" + c.variant + "/" + std::to_string(c.frame));
  }
  int failed = 0;
  for (const auto& c : results) failed += !c.ok();
  {
    std::ostringstream os;
    os << results.size() << " cases (" << units.size() << " frames x " << methods.size()
       << " methods), " << failed << " failed. Reference: " << reference << ".";
    if (study_json.contains("cohort") && study_json.contains("phantom")) {
      const int frames = study_json["phantom"].value("motion", json::object()).value("frames", 25);
      const std::size_t variants =
          study_json.contains("variants") ? study_json["variants"].size() : 1;
      const int per_subject = study_json.value("frames", "all") == "ed-es" ? 2 : frames;
      summary.expected_cases = static_cast<int>(
          cohort.size() * variants * static_cast<std::size_t>(per_subject) * methods.size());
      if (summary.expected_cases > summary.cases)
        os << " PARTIAL RUN: " << summary.cases << " of " << summary.expected_cases
           << " cases are done; the figures below show what is there.";
    }
    doc.p(os.str());
  }
}

// Table I.
void write_subjects(const Run& run, Doc& doc) {
  const json& cohort = run.cohort;
  if (!cohort.empty()) {
    doc.h(2, "Table I: subjects");
    std::vector<std::vector<std::string>> rows;
    // 0 is "not given": no age or BSA, the shape's own EDV, ESV 45 % of EDV.
    auto given = [](double v, int digits) { return v > 0 ? num(v, digits) : std::string("-"); };
    for (const auto& s : cohort) {
      const double edv = s["edv_ml"].get<double>(), esv = s["esv_ml"].get<double>();
      rows.push_back({s["id"].get<std::string>(), s["sex"].get<std::string>(),
                      given(s["age_years"].get<int>(), 0), given(s["bsa_m2"].get<double>(), 1),
                      num(s["rr_ms"].get<double>(), 0), edv > 0 ? num(edv, 1) : "the shape's own",
                      esv > 0 ? num(esv, 1) : "45 % of EDV"});
    }
    doc.table(
        {"Patient", "Gender", "Age", "BSA (m^2)", "RR (ms)", "target EDV (mL)", "target ESV (mL)"},
        rows);
  }
}

// Figures: scatter and Bland-Altman per method against the reference.
void write_agreement_figures(const Run& run, const std::vector<studies::AgreementRow>& rows,
                             const json& subjects, Doc& doc) {
  const std::string& reference = run.reference;
  std::map<std::string, std::map<std::string, std::pair<double, double>>> vols;
  for (const auto& s : subjects)
    vols[s["method"].get<std::string>()]
        [s["subject"].get<std::string>() + "/" + s["variant"].get<std::string>()] = {
            s["edv_ml"].get<double>(), s["esv_ml"].get<double>()};
  doc.h(2, "Figures");
  int fig = 0;
  for (const auto& r : rows) {
    if (!r.computed || (r.against != reference && fig > 0 && r.against == "truth" &&
                        reference != "truth" && fig > 8))
      continue;
    std::vector<double> x, y;
    for (const auto& [id, v] : vols[r.method]) {
      auto it = vols[r.against].find(id);
      if (it == vols[r.against].end()) continue;
      x.push_back(r.phase == "ED" ? v.first : v.second);
      y.push_back(r.phase == "ED" ? it->second.first : it->second.second);
    }
    const double lo =
        std::min(*std::min_element(x.begin(), x.end()), *std::min_element(y.begin(), y.end()));
    const double hi =
        std::max(*std::max_element(x.begin(), x.end()), *std::max_element(y.begin(), y.end()));
    const auto& reg = r.stats.regression;
    PlotSpec sp{r.phase + " volume: " + r.method + " vs " + r.against, r.against + " (mL)",
                r.method + " (mL)"};
    // x axis: the reference; y: the method. Regression of method on reference.
    std::vector<double> xr = {lo, hi};
    const double slope = 1.0 / (reg.slope == 0 ? 1 : reg.slope),
                 icpt = -reg.intercept / (reg.slope == 0 ? 1 : reg.slope);
    doc.image("scatter_" + std::to_string(fig), sp.title,
              plot_png(sp, {{"cases", y, x, false},
                            {"identity", xr, xr, true},
                            {"regression", xr, {slope * lo + icpt, slope * hi + icpt}, true}}));
    std::vector<double> means, diffs;
    for (std::size_t i = 0; i < x.size(); ++i) {
      means.push_back(0.5 * (x[i] + y[i]));
      diffs.push_back(x[i] - y[i]);
    }
    const double mlo = *std::min_element(means.begin(), means.end()),
                 mhi = *std::max_element(means.begin(), means.end());
    const auto& ba = r.stats.bland_altman;
    PlotSpec bs{r.phase + " Bland-Altman: " + r.method + " - " + r.against, "mean of the two (mL)",
                "difference (mL)"};
    doc.image("bland_altman_" + std::to_string(fig), bs.title,
              plot_png(bs, {{"cases", means, diffs, false},
                            {"bias", {mlo, mhi}, {ba.bias, ba.bias}, true},
                            {"lower limit", {mlo, mhi}, {ba.lower_limit, ba.lower_limit}, true},
                            {"upper limit", {mlo, mhi}, {ba.upper_limit, ba.upper_limit}, true}}));
    ++fig;
  }
}

// Volume-time curves of the first subjects.
void write_volume_curves(const json& subjects, Doc& doc) {
  std::map<std::string, std::vector<Series>> curves;
  std::map<std::string, std::string> marks;
  for (const auto& s : subjects) {
    const std::string id =
        s["subject"].get<std::string>() + " / " + s["variant"].get<std::string>();
    if (curves.size() >= 4 && !curves.count(id)) continue;
    Series se{s["method"].get<std::string>(), {}, {}, true};
    for (const auto& f : s["frames"]) se.x.push_back(f.get<double>());
    for (const auto& v : s["volume_ml"]) se.y.push_back(v.get<double>());
    if (se.x.size() < 3) continue;
    curves[id].push_back(se);
    marks[id] += s["method"].get<std::string>() + ": ED " +
                 std::to_string(s["ed_frame"].get<int>()) + ", ES " +
                 std::to_string(s["es_frame"].get<int>()) + ", EF " +
                 num(s["ef_percent"].get<double>()) + " %; ";
    // ED and ES marked as points.
    curves[id].push_back({s["method"].get<std::string>() + " ED/ES",
                          {s["ed_frame"].get<double>(), s["es_frame"].get<double>()},
                          {s["edv_ml"].get<double>(), s["esv_ml"].get<double>()},
                          false});
  }
  for (auto& [id, m] : marks)
    if (m.size() >= 2) m.resize(m.size() - 2);  // the last "; "
  int k = 0;
  for (const auto& [id, series] : curves) {
    doc.image("curve_" + std::to_string(k++),
              "Volume over the cycle, " + id + " (" + marks[id] + ")",
              plot_png({"Volume-time curve: " + id, "frame", "volume (mL)"}, series));
  }
}

// Mesh quality histograms (the paper's Fig. 11), over all graph-cut cases.
void write_quality_histograms(const Run& run, Doc& doc) {
  const auto& results = run.results;
  // Peers (voxel-contours) record histograms too; the figure is the paper's method's.
  std::set<std::string> graph_cuts;
  for (const auto& m : run.study.value("methods", json::array()))
    if (m.value("kind", "") == "graph-cut") graph_cuts.insert(m.value("name", ""));
  std::vector<int> angles, radius;
  for (const auto& c : results) {
    if (!c.mesh || !graph_cuts.count(c.method)) continue;
    const auto& a = c.mesh->angle_histogram_5deg;
    const auto& r = c.mesh->radius_ratio_histogram;
    if (angles.empty()) angles.assign(a.size(), 0);
    if (radius.empty()) radius.assign(r.size(), 0);
    for (std::size_t i = 0; i < a.size() && i < angles.size(); ++i) angles[i] += a[i];
    for (std::size_t i = 0; i < r.size() && i < radius.size(); ++i) radius[i] += r[i];
  }
  if (!angles.empty()) {
    doc.image("quality_radius_ratio", "Fig. 11(a): radius ratio of all triangles (1 = equilateral)",
              histogram_png({"Triangle quality: radius ratio", "radius ratio", "triangles"}, radius,
                            1, 3));
    doc.image(
        "quality_angles", "Fig. 11(b): distribution of all triangle angles",
        histogram_png({"Triangle angle distribution", "angle (deg)", "angles"}, angles, 0, 180));
  }
}

// Volume error against slice spacing (accuracy studies).
void write_error_against_spacing(const Run& run, Doc& doc) {
  const json& study_json = run.study;
  const auto& results = run.results;
  if (study_json.contains("variants")) {
    std::map<std::string, double> spacing_of;
    std::map<std::string, std::string> family_of;
    const double base_spacing =
        study_json["phantom"].value("acquisition", json::object()).value("slice_thickness_mm", 8.0);
    for (const auto& v : study_json["variants"]) {
      const auto ph = v.value("phantom", json::object());
      const auto acq = ph.value("acquisition", json::object());
      spacing_of[v["name"].get<std::string>()] =
          acq.value("slice_thickness_mm", base_spacing) + acq.value("slice_gap_mm", 0.0);
      family_of[v["name"].get<std::string>()] =
          ph.value("family", study_json["phantom"].value("family", "")) +
          (acq.value("mode", std::string("exact")) == "exact"
               ? ""
               : " (" + acq.value("mode", std::string("")) + ")");
    }
    std::set<double> distinct;
    for (const auto& [k, v] : spacing_of) distinct.insert(v);
    if (distinct.size() > 1) {
      std::map<std::string, std::map<double, std::pair<double, int>>>
          acc;  // family/method -> spacing -> (sum |err|, n)
      for (const auto& c : results) {
        const double e = c.truth ? c.truth->error_percent : NAN;
        if (!c.ok() || !std::isfinite(e) || !spacing_of.count(c.variant)) continue;
        auto& a = acc[family_of[c.variant] + " / " + c.method][spacing_of[c.variant]];
        a.first += std::abs(e);
        a.second++;
      }
      // Colour by family, line pattern by method.
      std::map<std::string, int> family_index, method_index;
      for (const auto& c : results)
        if (spacing_of.count(c.variant)) {
          family_index.emplace(family_of[c.variant], static_cast<int>(family_index.size()));
          method_index.emplace(c.method, static_cast<int>(method_index.size()));
        }
      std::vector<Series> series;
      for (const auto& [k, m] : acc) {
        if (m.size() < 2) continue;
        Series s{k, {}, {}, true};
        const auto cut = k.find(" / ");
        s.colour = family_index.at(k.substr(0, cut));
        s.pattern = method_index.at(k.substr(cut + 3));
        for (const auto& [sp, a] : m) {
          s.x.push_back(sp);
          s.y.push_back(a.first / a.second);
        }
        series.push_back(s);
      }
      if (!series.empty())
        doc.image("error_vs_spacing",
                  "Mean absolute volume error against slice spacing, per phantom family and method",
                  plot_png({"Volume error vs slice spacing", "slice spacing (mm)",
                            "mean |volume error| (%)", 900, 560},
                           series));
    }
  }
}

// Sweep curves (sensitivity studies): mean |volume error| for each variant
// (noise and acquisition sweeps), one line per method; and for each method
// (parameter sweeps), one line per variant. Categories keep the order of
// the study file.
void write_sweep_curves(const Run& run, Doc& doc) {
  const json& study_json = run.study;
  const auto& results = run.results;
  if (study_json.contains("variants") && study_json.contains("methods")) {
    std::vector<std::string> variants, methods;
    for (const auto& v : study_json["variants"]) variants.push_back(v.value("name", std::string()));
    for (const auto& m : study_json["methods"]) methods.push_back(m.value("name", std::string()));
    std::set<double> spacings;
    for (const auto& v : study_json["variants"])
      spacings.insert(v.value("phantom", json::object())
                          .value("acquisition", json::object())
                          .value("slice_thickness_mm", 0.0));
    if (spacings.size() <= 1 && (variants.size() > 1 || methods.size() > 2)) {
      std::map<std::pair<std::string, std::string>, std::pair<double, int>>
          acc;  // (variant, method) -> (sum |err|, n)
      for (const auto& c : results) {
        const double e = c.truth ? c.truth->error_percent : NAN;
        if (!c.ok() || !std::isfinite(e)) continue;
        auto& a = acc[{c.variant, c.method}];
        a.first += std::abs(e);
        a.second++;
      }
      auto curve = [&](const std::string& name, const std::vector<std::string>& along,
                       bool along_variants) {
        Series s{name, {}, {}, true};
        for (std::size_t i = 0; i < along.size(); ++i) {
          const auto key =
              along_variants ? std::make_pair(along[i], name) : std::make_pair(name, along[i]);
          if (auto it = acc.find(key); it != acc.end()) {
            s.x.push_back(static_cast<double>(i));
            s.y.push_back(it->second.first / it->second.second);
          }
        }
        return s;
      };
      if (variants.size() > 1) {
        std::vector<Series> series;
        for (const auto& m : methods) series.push_back(curve(m, variants, true));
        PlotSpec spec{
            "Sweep over variants", "variant", "mean |volume error| (%)", 1000, 560, variants};
        doc.image("sweep_variants",
                  "Mean absolute volume error for each variant of the study, one line per method",
                  plot_png(spec, series));
      }
      if (methods.size() > 2) {
        std::vector<Series> series;
        for (const auto& v : variants) series.push_back(curve(v, methods, false));
        PlotSpec spec{
            "Sweep over methods", "method", "mean |volume error| (%)", 1000, 560, methods};
        doc.image("sweep_methods",
                  "Mean absolute volume error for each method of the study, one line per variant",
                  plot_png(spec, series));
      }
    }
  }
}

// Whether the study runs a graph-cut method (the model rendered is its).
bool has_graph_cut(const json& study) {
  if (!study.contains("methods") || !study["methods"].is_array()) return false;
  for (const auto& m : study["methods"])
    if (m.is_object() && m.value("kind", "") == "graph-cut") return true;
  return false;
}

// A rendered model with its distance to truth.
void write_model_render(const Run& run, const ReportParams& params, Doc& doc) {
  const json& study_json = run.study;
  const fs::path& run_dir = run.dir;
  if (params.render_model && study_json.contains("cohort") && can_render()) {
    try {
      const auto study = studies::parse_study(study_json, "study.json", run_dir);
      const studies::Method* gc = nullptr;
      for (const auto& m : study.methods)
        if (studies::graph_cut_params(m)) gc = &m;
      if (gc && !study.subjects.empty() && !study.variants.empty()) {
        const auto series = phantoms::generate_series(study.variants[0].spec, study.subjects[0], 0);
        auto r = recon::reconstruct_frame(series.contours, series.truth.ed_frame,
                                          *studies::graph_cut_params(*gc));
        const auto shape = series.truth.frame_shape(series.truth.ed_frame);
        std::vector<double> d;
        for (const auto& v : r.mesh.vertices)
          d.push_back(shape->closest_surface_point(v).signed_distance_mm);
        r.mesh.point_data["distance_to_truth_mm"] = d;
        doc.image("model",
                  "Reconstructed model (" + study.subjects[0].id + ", " + study.variants[0].name +
                      ", ED), three views, coloured by signed distance to the true surface (mm)",
                  render_mesh_png(r.mesh, "distance_to_truth_mm", -2, 2,
                                  study.subjects[0].id + " ED, " + gc->name));
      }
    } catch (const std::exception& e) {
      doc.p(std::string("Model render skipped: ") + e.what());
    }
  } else if (params.render_model && study_json.contains("cohort") && has_graph_cut(study_json)) {
    doc.p("[Model renders: not rendered, no display available; run under xvfb-run]");
    ++doc.not_rendered;
  }
}

// Warnings of the reconstructions: repaired contours, contours left out.
void write_warnings(const Run& run, Doc& doc) {
  const auto& results = run.results;
  std::vector<std::pair<std::string, std::string>> listed;
  int cases_warned = 0, left_out = 0;
  for (const auto& c : results) {
    if (c.warnings.empty()) continue;
    ++cases_warned;
    for (const auto& text : c.warnings) {
      left_out += text.find("is not connected") != std::string::npos;
      listed.emplace_back(c.key, text);
    }
  }
  if (cases_warned > 0) {
    doc.h(2, "Reconstruction warnings");
    std::ostringstream os;
    os << listed.size() << " warnings in " << cases_warned << " cases; " << left_out
       << " of them a measured contour left out of the surface (not connected to the rest of the "
          "cut).";
    constexpr std::size_t kShown = 25;
    if (listed.size() > kShown)
      os << " The first " << kShown << " are listed; all are in results.jsonl.";
    doc.p(os.str());
    std::vector<std::vector<std::string>> rows;
    for (std::size_t i = 0; i < listed.size() && i < kShown; ++i)
      rows.push_back({esc(listed[i].first), esc(listed[i].second)});
    doc.table({"case", "warning"}, rows);
  }
}

// Provenance.
void write_provenance(const Run& run, const ReportParams& params, Doc& doc) {
  const json& study_json = run.study;
  const fs::path& run_dir = run.dir;
  doc.h(2, "Provenance");
  struct utsname u {};
  uname(&u);
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  std::ostringstream boost;
  boost << BOOST_VERSION / 100000 << "." << BOOST_VERSION / 100 % 1000 << "."
        << BOOST_VERSION % 100;
  doc.table(
      {"item", "value"},
      {{"rvbench", params.version + " (commit " + params.commit + ")"},
       {"study file hash (FNV-1a of study.json)", fnv1a(read_text_file(run_dir / "study.json"))},
       {"seed", std::to_string(study_json.value("seed", 0))},
       {"libraries", std::string("CGAL ") + CGAL_VERSION_STR + ", VTK " + VTK_VERSION + ", Boost " +
                         boost.str() + ", TetGen 1.5, maxflow 3"},
       {"generated", date},
       {"machine",
        std::string(u.sysname) + " " + u.release + " " + u.machine + " (" + u.nodename + ")"},
       {"results", fs::absolute(run_dir).string()}});
}

}  // namespace

ReportSummary write_report(const fs::path& run_dir, const ReportParams& params) {
  const Run run = load_run(run_dir);
  ReportSummary summary;
  summary.cases = static_cast<int>(run.results.size());
  Doc doc;
  doc.dir = params.out_dir.empty() ? run_dir / "report" : params.out_dir;
  fs::create_directories(doc.dir);
  const json& study_json = run.study;
  const std::string name = study_json.value("name", "study");
  doc.html << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>rvbench report: "
           << esc(name)
           << "</title><style>body{font-family:sans-serif;max-width:1250px;margin:auto;padding:1em}"
              "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px "
              "8px;text-align:right}"
              "th{background:#eee}figure{display:inline-block;margin:0.5em}img{max-width:100%}."
              "missing{color:#a00}"
              "</style></head><body>\n";
  doc.h(1, "rvbench report: " + name);
  if (study_json.contains("description")) doc.p(study_json["description"].get<std::string>());

  write_completeness(run, doc, summary);
  write_subjects(run, doc);
  const auto rows = studies::ed_es_rows(run.results, run.reference);
  write_ed_es_table(rows, doc);
  write_accuracy(run, doc);
  write_method_comparison(run, doc);
  write_region_errors(run, doc);
  write_volume_bias(run, doc);
  const json subjects = studies::subject_summaries(run.results);
  write_agreement_figures(run, rows, subjects, doc);
  write_volume_curves(subjects, doc);
  write_quality_histograms(run, doc);
  write_error_against_spacing(run, doc);
  write_sweep_curves(run, doc);
  write_model_render(run, params, doc);
  write_failed_cases(run, doc);
  write_warnings(run, doc);
  write_stage_timings(run, doc);
  write_provenance(run, params, doc);
  doc.html << "</body></html>\n";
  summary.html = doc.dir / "report.html";
  summary.markdown = doc.dir / "report.md";
  write_file_atomically(summary.html, doc.html.str());
  write_file_atomically(summary.markdown, doc.md.str());
  summary.images = doc.images;
  summary.not_rendered = doc.not_rendered;
  return summary;
}

}  // namespace rvbench::reports
