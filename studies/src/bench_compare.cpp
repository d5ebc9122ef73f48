#include "studies/bench_compare.h"

#include <cmath>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"

namespace rvbench::studies {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct BenchFile {
  std::string context;
  std::vector<std::pair<std::string, double>> times_ms;  // file order
};

double unit_to_ms(const std::string& unit, const std::string& where) {
  if (unit == "ns") return 1e-6;
  if (unit == "us") return 1e-3;
  if (unit == "ms") return 1.0;
  if (unit == "s") return 1e3;
  throw InvalidInputError(where + ": unknown time_unit '" + unit + "'");
}

BenchFile read_bench_file(const fs::path& path, const std::string& which) {
  const std::string where = "'" + path.string() + "'";
  json j;
  try {
    j = json::parse(read_text_file(path));
  } catch (const json::exception& e) {
    throw InvalidInputError(where + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("benchmarks") || !j["benchmarks"].is_array())
    throw InvalidInputError(where + ": not a Google Benchmark JSON file (no 'benchmarks' array)");
  BenchFile out;
  try {
    const json c = j.value("context", json::object());
    std::ostringstream ctx;
    ctx << c.value("host_name", std::string("?")) << ", " << c.value("num_cpus", 0) << " CPUs at "
        << c.value("mhz_per_cpu", 0) << " MHz, " << c.value("library_build_type", std::string("?"))
        << " library, " << c.value("date", std::string("?"));
    out.context = ctx.str();
    bool any_aggregate = false;
    for (const auto& b : j["benchmarks"])
      any_aggregate |= b.value("run_type", std::string("iteration")) == "aggregate";
    for (const auto& b : j["benchmarks"]) {
      const std::string run_type = b.value("run_type", std::string("iteration"));
      std::string name = b.at("name").get<std::string>();
      if (any_aggregate) {
        if (run_type != "aggregate" || b.value("aggregate_name", std::string()) != "median")
          continue;
        name = b.value("run_name", name);
      } else if (run_type != "iteration") {
        continue;
      }
      const char* key = which == "cpu" ? "cpu_time" : "real_time";
      const double t =
          b.at(key).get<double>() * unit_to_ms(b.value("time_unit", std::string("ns")), where);
      if (!std::isfinite(t) || t < 0)
        throw InvalidInputError(where + ": benchmark '" + name + "' has no valid time");
      out.times_ms.emplace_back(name, t);
    }
  } catch (const json::exception& e) {
    throw InvalidInputError(where + ": malformed benchmark entry (" + e.what() + ")");
  }
  if (out.times_ms.empty()) throw InvalidInputError(where + ": holds no benchmark results");
  return out;
}

std::string format_ms(double ms) {
  std::ostringstream s;
  s << std::setprecision(ms < 1 ? 3 : 4) << ms;
  return s.str();
}

}  // namespace

BenchComparisonReport compare_benchmarks(const fs::path& old_json, const fs::path& new_json,
                                         const BenchCompareParams& params) {
  if (!(params.threshold >= 0 && params.threshold < 1))
    throw InvalidInputError("bench compare: threshold must lie in [0, 1)");
  if (params.time != "real" && params.time != "cpu")
    throw InvalidInputError("bench compare: time must be \"real\" or \"cpu\"");
  const BenchFile a = read_bench_file(old_json, params.time);
  const BenchFile b = read_bench_file(new_json, params.time);
  BenchComparisonReport r;
  r.old_context = a.context;
  r.new_context = b.context;
  std::map<std::string, double> new_times(b.times_ms.begin(), b.times_ms.end());
  std::map<std::string, bool> seen;
  for (const auto& [name, t_old] : a.times_ms) {
    BenchComparison c;
    c.name = name;
    c.old_ms = t_old;
    seen[name] = true;
    if (auto it = new_times.find(name); it != new_times.end()) {
      c.new_ms = it->second;
      c.ratio = t_old > 0 ? c.new_ms / t_old : (c.new_ms > 0 ? INFINITY : 1.0);
      if (c.ratio > 1 + params.threshold) {
        c.verdict = "slower";
        ++r.slower;
      } else if (c.ratio < 1 - params.threshold) {
        c.verdict = "faster";
        ++r.faster;
      } else {
        c.verdict = "same";
      }
    } else {
      c.verdict = "only old";
    }
    r.rows.push_back(c);
  }
  for (const auto& [name, t_new] : b.times_ms)
    if (!seen.count(name)) r.rows.push_back({name, 0, t_new, 0, "only new"});
  return r;
}

std::string BenchComparisonReport::table() const {
  std::size_t w = 9;
  for (const auto& r : rows) w = std::max(w, r.name.size());
  std::ostringstream s;
  s << "old: " << old_context << "\nnew: " << new_context << "\n\n";
  s << std::left << std::setw(static_cast<int>(w)) << "benchmark" << std::right << std::setw(12)
    << "old ms" << std::setw(12) << "new ms" << std::setw(9) << "new/old"
    << "  verdict\n";
  for (const auto& r : rows) {
    s << std::left << std::setw(static_cast<int>(w)) << r.name << std::right << std::setw(12)
      << (r.verdict == "only new" ? "-" : format_ms(r.old_ms)) << std::setw(12)
      << (r.verdict == "only old" ? "-" : format_ms(r.new_ms)) << std::setw(9);
    if (r.ratio > 0) {
      std::ostringstream q;
      q << std::fixed << std::setprecision(3) << r.ratio;
      s << q.str();
    } else {
      s << "-";
    }
    s << "  " << r.verdict << "\n";
  }
  s << "\n" << slower << " slower, " << faster << " faster\n";
  return s.str();
}

}  // namespace rvbench::studies
