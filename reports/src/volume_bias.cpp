// The volume-bias section: where a method's volume is off in one direction,
// with the confidence interval that says whether the bias is real.
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <map>
#include <set>

#include "reports/plots.h"
#include "sections.h"

namespace rvbench::reports::detail {
using studies::CaseResult;

namespace {

struct BiasKey {
  std::string family;
  Configuration config;
  bool operator<(const BiasKey& o) const {
    return std::tie(family, config) < std::tie(o.family, o.config);
  }
};

struct BiasLists {
  std::vector<double> error, cut, smoothed;  // signed, % of truth
};

// Half width of the 95 % confidence interval of the mean (Student's t).
double ci_half_width(const std::vector<double>& v) {
  if (v.size() < 2) return NAN;
  const boost::math::students_t t(static_cast<double>(v.size() - 1));
  return boost::math::quantile(boost::math::complement(t, 0.025)) * sample_sd(v) /
         std::sqrt(static_cast<double>(v.size()));
}

std::string with_ci(const std::vector<double>& v) {
  if (v.empty()) return "-";
  const double m = mean(v), h = ci_half_width(v);
  // Appended piece by piece: g++ 12 warns falsely (-Wrestrict) on a chain of
  // std::string operator+ starting from a literal.
  std::string s = m >= 0 ? "+" : "";
  s += num(m, 2);
  if (std::isfinite(h)) {
    s += " &plusmn; ";
    s += num(h, 2);
  }
  return s;
}

// method -> (family, configuration) -> signed errors, from the cases with truth.
std::map<std::string, std::map<BiasKey, BiasLists>> collect(const Run& run) {
  const auto config_of = configurations(run.study);
  std::map<std::string, std::map<BiasKey, BiasLists>> by;
  for (const CaseResult& c : run.results) {
    if (!c.ok() || !c.truth || !std::isfinite(c.truth->error_percent)) continue;
    const auto it = config_of.find(c.variant);
    if (it == config_of.end()) continue;
    BiasLists& l = by[c.method][{it->second.family, it->second}];
    l.error.push_back(c.truth->error_percent);
    const double truth = c.truth->truth_ml;
    if (c.volume_cut_ml) l.cut.push_back(100 * (*c.volume_cut_ml / truth - 1));
    if (c.volume_smoothed_ml) l.smoothed.push_back(100 * (*c.volume_smoothed_ml / truth - 1));
  }
  return by;
}

// Signed error against slice spacing: one line per method and contours,
// families pooled.
void write_bias_plot(const Run& run, const std::map<std::string, std::map<BiasKey, BiasLists>>& by,
                     Doc& doc) {
  std::vector<Series> series;
  const auto methods = method_order(run);
  for (std::size_t mi = 0; mi < methods.size(); ++mi) {
    const auto m = by.find(methods[mi]);
    if (m == by.end()) continue;
    std::map<std::string, std::map<double, std::vector<double>>> pooled;  // contours -> spacing
    for (const auto& [k, l] : m->second)
      for (double e : l.error) pooled[k.config.contours][k.config.spacing_mm].push_back(e);
    int pattern = 0;
    for (const auto& [contours, at] : pooled) {
      Series s;
      s.name = methods[mi] + (contours == "exact" ? "" : " (" + contours + ")");
      s.colour = static_cast<int>(mi);
      s.pattern = pattern++;
      for (const auto& [mm, e] : at) {
        s.x.push_back(mm);
        s.y.push_back(mean(e));
      }
      if (s.x.size() >= 2) series.push_back(s);
    }
  }
  if (series.empty()) return;
  doc.image("volume_bias",
            "Mean signed volume error against slice spacing, one line per method and contour "
            "kind (families pooled); 0 is unbiased",
            plot_png({"signed volume error vs slice spacing", "slice spacing (mm)",
                      "mean signed volume error (%)", 900, 560},
                     series));
}

}  // namespace

void write_volume_bias(const Run& run, Doc& doc, bool plots) {
  const auto by = collect(run);
  if (by.empty()) return;
  doc.h(2, "Volume bias");
  doc.p(
      "Mean signed volume error against the exact volume (%), with the half width of its 95 % "
      "confidence interval (Student's t over the cases: subjects and frames), per method, "
      "family, slice spacing and contours. An interval that excludes 0 is a bias, not noise. "
      "For the graph cut, the same for the cut's surface and the smoothed one: where the bias "
      "comes from.");
  std::vector<std::vector<std::string>> rows;
  for (const auto& m : method_order(run)) {
    const auto it = by.find(m);
    if (it == by.end()) continue;
    for (const auto& [k, l] : it->second)
      rows.push_back({esc(m), esc(k.family), num(k.config.spacing_mm, 0), esc(k.config.contours),
                      std::to_string(l.error.size()), with_ci(l.error), with_ci(l.cut),
                      with_ci(l.smoothed)});
  }
  doc.table(
      {"method", "family", "spacing mm", "contours", "cases", "bias %", "cut %", "smoothed %"},
      rows);
  if (plots) write_bias_plot(run, by, doc);
}

}  // namespace rvbench::reports::detail
