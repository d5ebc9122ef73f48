// The method-comparison section: every method side by side per
// configuration (slice spacing and contours), two plots against slice
// spacing, and a ranking sentence computed from the numbers.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "metrics/agreement.h"
#include "reports/plots.h"
#include "rvbench/errors.h"
#include "sections.h"

namespace rvbench::reports::detail {
using nlohmann::json;
using studies::CaseResult;

namespace {
bool has_noise(const json& noise) {
  for (const auto& [k, v] : noise.items())
    if (v.is_number() && v.get<double>() != 0) return true;
  return false;
}

}  // namespace

std::map<std::string, Configuration> configurations(const json& study) {
  std::map<std::string, Configuration> out;
  const json base = study.value("phantom", json::object());
  const json base_acq = base.value("acquisition", json::object());
  // A phantom study without variants runs its "phantom" as variant "base".
  json variants = study.value("variants", json::array());
  if (variants.empty() && !study.contains("inputs")) variants.push_back({{"name", "base"}});
  for (const auto& v : variants) {
    const json ph = v.value("phantom", json::object());
    const json acq = ph.value("acquisition", json::object());
    Configuration c;
    c.spacing_mm = acq.value("slice_thickness_mm", base_acq.value("slice_thickness_mm", 8.0)) +
                   acq.value("slice_gap_mm", base_acq.value("slice_gap_mm", 0.0));
    c.contours = acq.value("mode", base_acq.value("mode", std::string("exact")));
    c.family = ph.value("family", base.value("family", std::string("crescent-rv")));
    const std::string format = v.value("input_format", std::string("json"));
    if (format == "nifti") c.contours = "label map";
    if (format == "rtstruct") c.contours += " (RTSTRUCT)";
    if (has_noise(ph.contains("noise") ? ph["noise"] : base.value("noise", json::object())))
      c.contours += " + noise";
    out[v.value("name", std::string())] = c;
  }
  return out;
}

std::string cell(double v, int digits) { return std::isfinite(v) ? num(v, digits) : "-"; }

// The methods in the order of the study file.
std::vector<std::string> method_order(const Run& run) {
  std::vector<std::string> out;
  for (const auto& m : run.study.value("methods", json::array()))
    out.push_back(m.value("name", std::string()));
  return out;
}

namespace {

struct Tally {
  int cases = 0, ok = 0, valid = 0, with_validity = 0, genus0 = 0, with_genus = 0;
  std::vector<double> error, error_ml, volume, truth, mean_d, p95_d, haus_d, share30, time;
  void add(const CaseResult& c) {
    ++cases;
    if (!c.ok()) return;
    ++ok;
    if (c.truth && std::isfinite(c.truth->error_percent)) {
      error.push_back(c.truth->error_percent);
      error_ml.push_back(c.truth->error_ml);
      volume.push_back(c.volume_ml.value_or(NAN));
      truth.push_back(c.truth->truth_ml);
    }
    if (c.surface && std::isfinite(c.surface->mean_mm)) {
      mean_d.push_back(c.surface->mean_mm);
      p95_d.push_back(c.surface->p95_mm);
      haus_d.push_back(c.surface->hausdorff_mm);
    }
    if (c.mesh) {
      if (std::isfinite(c.mesh->share_min_angle_30)) share30.push_back(c.mesh->share_min_angle_30);
      ++with_validity;
      valid += c.mesh->valid ? 1 : 0;
      ++with_genus;
      genus0 += c.mesh->genus == 0 ? 1 : 0;
    }
    if (c.method_ms && std::isfinite(*c.method_ms)) time.push_back(*c.method_ms);
  }
};

double mean_abs(const std::vector<double>& v) {
  std::vector<double> a;
  for (double x : v) a.push_back(std::abs(x));
  return mean(a);
}
double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
std::string share(int part, int whole) {
  return whole ? num(100.0 * part / whole, 0) : std::string("-");
}

// "a 0.21 mm, b 0.30 mm and c 0.33 mm": the methods by a statistic, lowest first.
std::string ranked(std::vector<std::pair<double, std::string>> v, int digits,
                   const std::string& unit) {
  std::sort(v.begin(), v.end());
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) s += i + 1 == v.size() ? " and " : ", ";
    s += v[i].second + " " + num(v[i].first, digits) + unit;
  }
  return s;
}

using Tallies = std::map<std::string, std::map<Configuration, Tally>>;  // method -> config

void write_comparison_table(const std::vector<std::string>& methods, Tallies& by, bool phantoms,
                            Doc& doc) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& m : methods) {
    if (!by.count(m)) continue;
    for (const auto& [k, t] : by[m]) {
      std::string r = "-", icc = "-";
      if (t.volume.size() >= 3) {
        try {
          const auto a = agreement(t.volume, t.truth);
          r = num(a.pearson.r, 3);
          icc = num(a.icc.icc_3_1, 3);
        } catch (const InvalidInputError&) {  // no variance: not defined
        }
      }
      rows.push_back(
          {esc(m), phantoms ? num(k.spacing_mm, 0) : "-", esc(k.contours), std::to_string(t.cases),
           std::to_string(t.cases - t.ok),
           t.error.empty() ? "-"
                           : cell(mean(t.error), 2) + " &plusmn; " + cell(sample_sd(t.error), 2),
           cell(mean(t.error_ml), 2), r, icc, cell(mean(t.mean_d), 2), cell(mean(t.p95_d), 2),
           cell(mean(t.haus_d), 2), share(t.valid, t.with_validity), share(t.genus0, t.with_genus),
           t.share30.empty() ? "-" : num(100 * mean(t.share30), 1),
           cell(median(t.time), median(t.time) < 100 ? 1 : 0)});
    }
  }
  doc.table(
      {"method", "spacing mm", "contours", "cases", "failed", "volume error % (mean &plusmn; SD)",
       "bias mL", "r", "ICC", "mean dist mm", "p95 dist mm", "Hausdorff mm", "valid %", "genus 0 %",
       "angles >= 30 deg %", "time ms"},
      rows);
}

// Per configuration, which method is closest to the true surface: "in N of M
// configurations: method; in K: other".
std::string surface_wins(const std::vector<std::string>& methods, Tallies& by) {
  std::map<std::string, int> wins;
  int configs = 0;
  std::set<Configuration> all;
  for (const auto& [m, cs] : by)
    for (const auto& [k, t] : cs) all.insert(k);
  for (const auto& k : all) {
    std::string best;
    double best_d = INFINITY;
    for (const auto& m : methods) {
      if (!by.count(m) || !by[m].count(k)) continue;
      const double d = mean(by[m][k].mean_d);
      if (std::isfinite(d) && d < best_d) best_d = d, best = m;
    }
    if (!best.empty()) {
      ++wins[best];
      ++configs;
    }
  }
  if (configs == 0) return "";
  std::vector<std::pair<double, std::string>> w;
  for (const auto& [m, n] : wins) w.emplace_back(-n, m);
  std::sort(w.begin(), w.end());
  std::string text = "Closest to the true surface (lowest mean distance) in ";
  for (std::size_t i = 0; i < w.size(); ++i)
    text += (i ? "; in " : "") + std::to_string(static_cast<int>(-w[i].first)) +
            (i ? "" : " of " + std::to_string(configs) + " configurations") + ": " + w[i].second;
  return text + ". ";
}

// The ranking, from the numbers of the table.
void write_ranking(const std::vector<std::string>& methods, Tallies& by,
                   std::map<std::string, Tally>& overall, Doc& doc) {
  std::vector<std::pair<double, std::string>> by_distance, by_error, by_time;
  for (const auto& m : methods) {
    if (!overall.count(m)) continue;
    const Tally& t = overall[m];
    // A method with failed cases is ranked on the cases it completed: said.
    const std::string label = t.ok < t.cases ? m + " (" + std::to_string(t.ok) + " of " +
                                                   std::to_string(t.cases) + " cases)"
                                             : m;
    if (!t.mean_d.empty()) by_distance.emplace_back(mean(t.mean_d), label);
    if (!t.error.empty()) by_error.emplace_back(mean_abs(t.error), label);
    if (!t.time.empty()) by_time.emplace_back(median(t.time), m);
  }
  std::string text;
  if (!by_distance.empty())
    text += "Mean surface distance to truth over all cases with distances: " +
            ranked(by_distance, 2, " mm") + ". ";
  if (!by_error.empty()) text += "Mean absolute volume error: " + ranked(by_error, 2, " %") + ". ";
  text += surface_wins(methods, by);
  if (!by_time.empty()) text += "Median time per frame: " + ranked(by_time, 0, " ms") + ".";
  if (!text.empty()) doc.p(text);
}

// Against slice spacing, one line per method (solid: exact contours, other
// patterns: the other contour kinds).
void write_comparison_plots(const std::vector<std::string>& methods, Tallies& by,
                            const std::map<std::string, Configuration>& config_of, Doc& doc) {
  std::set<double> spacings;
  std::map<std::string, int> pattern_of;
  for (const auto& [v, k] : config_of) {
    spacings.insert(k.spacing_mm);
    pattern_of.emplace(k.contours, 0);
  }
  if (spacings.size() < 2) return;
  int next = 0;
  for (auto& [k, p] : pattern_of) p = k == "exact" ? 0 : ++next;
  auto plot = [&](const char* name, const char* caption, const char* y_label, bool distance) {
    std::vector<Series> series;
    for (std::size_t mi = 0; mi < methods.size(); ++mi) {
      const auto& m = methods[mi];
      if (!by.count(m)) continue;
      std::map<std::string, Series> lines;
      for (const auto& [k, t] : by[m]) {
        const double y = distance ? mean(t.mean_d) : mean_abs(t.error);
        if (!std::isfinite(y)) continue;
        auto& s = lines[k.contours];
        s.name = m + (k.contours == "exact" ? "" : " (" + k.contours + ")");
        s.colour = static_cast<int>(mi);
        s.pattern = pattern_of[k.contours];
        s.x.push_back(k.spacing_mm);
        s.y.push_back(y);
      }
      for (auto& [c, s] : lines)
        if (s.x.size() >= 2) series.push_back(s);
    }
    if (!series.empty())
      doc.image(name, caption,
                plot_png({std::string(y_label) + " vs slice spacing", "slice spacing (mm)", y_label,
                          900, 560},
                         series));
  };
  plot("comparison_volume_error",
       "Mean absolute volume error against slice spacing, one line per method and contour kind",
       "mean |volume error| (%)", false);
  plot("comparison_distance",
       "Mean surface distance to truth against slice spacing, one line per method and contour "
       "kind",
       "mean surface distance (mm)", true);
}

}  // namespace

void write_method_comparison(const Run& run, Doc& doc, bool plots) {
  const auto methods = method_order(run);
  if (methods.size() <= 2) return;
  const auto config_of = configurations(run.study);
  const bool phantoms = !config_of.empty();
  Tallies by;
  std::map<std::string, Tally> overall;
  for (const auto& c : run.results) {
    Configuration k{0, "input", ""};
    if (phantoms) {
      const auto it = config_of.find(c.variant);
      if (it == config_of.end()) continue;
      k = it->second;
    }
    by[c.method][k].add(c);
    overall[c.method].add(c);
  }
  doc.h(2, "Method comparison");
  doc.p(
      "Every method on the same cases, per slice spacing and contours (phantom families and "
      "frames pooled). Volume error against the exact volume; Pearson r and ICC(3,1) of the "
      "method's volumes against the exact ones; surface distances to the exact surface (mean "
      "of the cases' mean, 95th percentile and Hausdorff distances); valid: closed, manifold, "
      "outward, no degenerate or intersecting faces; time: the method alone, median per "
      "frame, measured in this run.");
  write_comparison_table(methods, by, phantoms, doc);
  write_ranking(methods, by, overall, doc);
  if (phantoms && plots) write_comparison_plots(methods, by, config_of, doc);
}

void write_region_errors(const Run& run, Doc& doc) {
  const auto config_of = configurations(run.study);
  if (config_of.empty()) return;
  // method -> (variant family part, configuration) -> region -> mean and p95 lists
  struct Lists {
    std::vector<double> mean[3], p95[3], max[3];
  };
  std::map<std::string, std::map<std::pair<Configuration, std::string>, Lists>> by;
  bool any = false;
  for (const auto& c : run.results) {
    if (!c.ok() || !c.surface || !c.surface->regions) continue;
    const auto it = config_of.find(c.variant);
    if (it == config_of.end()) continue;
    // The family is the variant name's first word (crescent-8mm-exact: crescent).
    const std::string family = c.variant.substr(0, c.variant.find('-'));
    Lists& l = by[c.method][{it->second, family}];
    for (std::size_t k = 0; k < 3; ++k) {
      const auto& r = (*c.surface->regions)[k];
      if (r.samples == 0) continue;
      l.mean[k].push_back(r.mean_mm);
      l.p95[k].push_back(r.p95_mm);
      l.max[k].push_back(r.max_mm);
      any = true;
    }
  }
  if (!any) return;
  doc.h(2, "Where the error falls");
  doc.p(
      "Surface distance to the exact surface by region: the truth's extent along the short-axis "
      "stack normal in thirds, base, mid and apex (area samples of the mesh and points of the "
      "truth, both directions, given to the third they lie in). Per method, slice spacing, "
      "contours and family: the cases' mean distance, 95th percentile and maximum, averaged.");
  std::vector<std::vector<std::string>> rows;
  for (const auto& m : method_order(run)) {
    if (!by.count(m)) continue;
    for (const auto& [key, l] : by[m]) {
      std::vector<std::string> row{esc(m), esc(key.second), num(key.first.spacing_mm, 0),
                                   esc(key.first.contours), std::to_string(l.mean[0].size())};
      for (int k = 0; k < 3; ++k)
        row.push_back(cell(mean(l.mean[k]), 2) + " / " + cell(mean(l.p95[k]), 2) + " / " +
                      cell(mean(l.max[k]), 1));
      rows.push_back(std::move(row));
    }
  }
  doc.table({"method", "family", "spacing mm", "contours", "cases", "base mean / p95 / max mm",
             "mid mean / p95 / max mm", "apex mean / p95 / max mm"},
            rows);
}

void write_failed_cases(const Run& run, Doc& doc) {
  std::vector<const CaseResult*> failed;
  for (const auto& c : run.results)
    if (!c.ok()) failed.push_back(&c);
  if (failed.empty()) return;
  doc.h(2, "Failed cases");
  std::map<std::string, int> reasons;
  for (const auto* c : failed) ++reasons[c->failure_reason.value_or("error")];
  std::string text = std::to_string(failed.size()) + " cases failed (";
  bool first = true;
  for (const auto& [r, n] : reasons) {
    text += (first ? "" : ", ") + std::to_string(n) + " " + r;
    first = false;
  }
  text += "); they count in no statistic above.";
  constexpr std::size_t kShown = 25;
  if (failed.size() > kShown)
    text += " The first " + std::to_string(kShown) + " are listed; all are in results.jsonl.";
  doc.p(text);
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 0; i < failed.size() && i < kShown; ++i) {
    const auto& c = *failed[i];
    std::string tail = c.stderr_tail.value_or("");
    while (!tail.empty() && tail.back() == '\n') tail.pop_back();
    const auto nl = tail.rfind('\n');
    if (nl != std::string::npos) tail = tail.substr(nl + 1);
    if (tail.size() > 160) tail = tail.substr(0, 157) + "...";
    rows.push_back({esc(c.key), esc(c.failure_reason.value_or("error")), esc(c.error), esc(tail)});
  }
  doc.table({"case", "reason", "error", "last line of stderr"}, rows);
}

}  // namespace rvbench::reports::detail
