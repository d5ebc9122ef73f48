// Per-subject volume curves, ED/ES, SV and EF, and the paper's ED/ES table.
#include <algorithm>
#include <cstdio>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "metrics/agreement.h"
#include "rvbench/errors.h"
#include "studies/study.h"

namespace rvbench::studies {
using nlohmann::json;

json subject_summaries(const std::vector<CaseResult>& results) {
  // (subject, variant, method) -> frame -> volume; truth likewise.
  // ED and ES come from frames that do not lack a slice both neighbours
  // have (CaseResult "complete"); the excluded frames are listed.
  std::map<std::tuple<std::string, std::string, std::string>, std::map<int, double>> curves;
  std::map<std::tuple<std::string, std::string, std::string>, std::set<int>> excluded;
  for (const auto& c : results) {
    if (!c.ok() || !c.volume_ml) continue;
    curves[{c.subject, c.variant, c.method}][c.frame] = *c.volume_ml;
    if (!c.complete) excluded[{c.subject, c.variant, c.method}].insert(c.frame);
    if (c.truth) curves[{c.subject, c.variant, "truth"}][c.frame] = c.truth->truth_ml;
  }
  json out = json::array();
  for (const auto& [k, curve] : curves) {
    const auto& skip = excluded[k];
    std::map<int, double> usable;
    for (const auto& [f, v] : curve)
      if (!skip.count(f)) usable[f] = v;
    // ED and ES are two frames: with fewer than two complete ones (a study
    // of ED and ES frames only, one of them lacking a slice) the incomplete
    // frames are used after all, and said so, rather than one frame
    // standing for both (a stroke volume of 0).
    const bool waived = usable.size() < 2 && curve.size() >= 2 && !skip.empty();
    if (usable.size() < 2) usable = curve;
    auto ed = std::max_element(usable.begin(), usable.end(),
                               [](auto& a, auto& b) { return a.second < b.second; });
    auto es = std::min_element(usable.begin(), usable.end(),
                               [](auto& a, auto& b) { return a.second < b.second; });
    json frames = json::array(), volumes = json::array();
    for (const auto& [f, v] : curve) {
      frames.push_back(f);
      volumes.push_back(v);
    }
    out.push_back({{"subject", std::get<0>(k)},
                   {"variant", std::get<1>(k)},
                   {"method", std::get<2>(k)},
                   {"frames", frames},
                   {"volume_ml", volumes},
                   {"ed_frame", ed->first},
                   {"es_frame", es->first},
                   {"edv_ml", ed->second},
                   {"esv_ml", es->second},
                   {"sv_ml", ed->second - es->second},
                   {"ef_percent", 100 * (ed->second - es->second) / ed->second},
                   {"excluded_frames",
                    waived ? std::vector<int>{} : std::vector<int>(skip.begin(), skip.end())}});
    if (waived) out.back()["incomplete_frames_used"] = std::vector<int>(skip.begin(), skip.end());
  }
  return out;
}

std::vector<AgreementRow> ed_es_rows(const std::vector<CaseResult>& results,
                                     const std::string& reference) {
  const json summaries = subject_summaries(results);
  std::map<std::string, std::map<std::string, std::pair<double, double>>>
      by_method;  // method -> subject/variant -> (edv, esv)
  for (const auto& s : summaries)
    by_method[s["method"].get<std::string>()]
             [s["subject"].get<std::string>() + "/" + s["variant"].get<std::string>()] = {
                 s["edv_ml"].get<double>(), s["esv_ml"].get<double>()};
  std::vector<AgreementRow> rows;
  auto row = [&](const std::string& m, const std::string& ref, bool ed) {
    AgreementRow r;
    r.phase = ed ? "ED" : "ES";
    r.method = m;
    r.against = ref;
    std::vector<double> x, y;
    for (const auto& [id, v] : by_method[m]) {
      auto it = by_method[ref].find(id);
      if (it == by_method[ref].end()) continue;
      x.push_back(ed ? v.first : v.second);
      y.push_back(ed ? it->second.first : it->second.second);
    }
    try {
      r.stats = agreement(x, y);
      r.computed = true;
    } catch (const InvalidInputError& e) {
      r.note = x.size() < 3 ? std::to_string(x.size()) + " pair" + (x.size() == 1 ? "" : "s") +
                                  ": too few for r, p and limits of agreement (needs 3)"
                            : std::string(e.what());
    }
    r.x = std::move(x);
    r.y = std::move(y);
    rows.push_back(r);
  };
  std::vector<std::string> methods;
  for (const auto& [m, v] : by_method)
    if (m != "truth") methods.push_back(m);
  for (bool ed : {true, false})
    for (const auto& m : methods) {
      if (m != reference && by_method.count(reference)) row(m, reference, ed);
      if (reference != "truth" && by_method.count("truth")) row(m, "truth", ed);
    }
  return rows;
}

std::string ed_es_table(const std::vector<CaseResult>& results, const std::string& reference) {
  std::ostringstream os;
  os << std::fixed;
  const auto rows = ed_es_rows(results, reference);
  // Columns as wide as the longest method name, so long names stay apart.
  int width = 16, against = 14;
  for (const auto& r : rows) {
    width = std::max(width, static_cast<int>(r.method.size()) + 2);
    against = std::max(against, static_cast<int>(r.against.size()) + 2);
  }
  os << std::left << std::setw(4) << "" << std::setw(width) << "method" << std::setw(against)
     << "against"
     << "  n   mean +- SD      ref +- SD       r         p  95% CI of r       bias [limits of "
        "agreement]  ICC(3,1)\n";
  for (const auto& r : rows) {
    os << std::left << std::setw(4) << r.phase << std::setw(width) << r.method << std::setw(against)
       << r.against;
    if (!r.computed) {
      if (!r.x.empty())
        os << std::right << std::setw(3) << r.x.size() << std::setprecision(1) << std::setw(8)
           << mean(r.x) << "        " << std::setw(8) << mean(r.y) << "        ";
      os << "  " << r.note << "\n";
      continue;
    }
    const auto& a = r.stats;
    char p[32];
    std::snprintf(p, sizeof p, "%.2g", a.pearson.p);
    os << std::right << std::setw(3) << a.n << std::setprecision(1) << std::setw(8) << a.mean_x
       << " +-" << std::setw(5) << a.sd_x << std::setw(8) << a.mean_y << " +-" << std::setw(5)
       << a.sd_y << std::setprecision(3) << std::setw(8) << a.pearson.r << std::setw(10) << p
       << "  [" << a.pearson.ci_low << ", " << a.pearson.ci_high << "]" << std::setprecision(1)
       << std::setw(8) << a.bland_altman.bias << " [" << a.bland_altman.lower_limit << ", "
       << a.bland_altman.upper_limit << "]" << std::setprecision(3) << std::setw(8) << a.icc.icc_3_1
       << "\n";
  }
  return os.str();
}

}  // namespace rvbench::studies
