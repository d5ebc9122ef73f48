// bench compare: ratios, verdicts, aggregates, units and malformed files.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "rvbench/errors.h"
#include "studies/bench_compare.h"

namespace {
using namespace rvbench;
using nlohmann::json;
namespace fs = std::filesystem;

fs::path write_json(const std::string& name, const json& j) {
  const fs::path p = fs::temp_directory_path() / ("rvbench-bench-" + name + ".json");
  std::ofstream(p) << j.dump();
  return p;
}

json run(const std::string& name, double real, double cpu, const std::string& unit) {
  return {{"name", name},      {"run_name", name}, {"run_type", "iteration"}, {"iterations", 10},
          {"real_time", real}, {"cpu_time", cpu},  {"time_unit", unit}};
}

json file(const json& benchmarks) {
  return {{"context",
           {{"host_name", "box"},
            {"num_cpus", 2},
            {"mhz_per_cpu", 2000},
            {"date", "the run's date"},
            {"library_build_type", "release"}}},
          {"benchmarks", benchmarks}};
}

TEST(BenchCompare, RatiosAndVerdicts) {
  // Times in different units on purpose: 2 ms = 2000 us = 2e6 ns.
  const auto a =
      write_json("a", file({run("BM_Stage/1", 2.0, 1.9, "ms"), run("BM_Fast", 1000, 900, "us"),
                            run("BM_Same", 5e6, 5e6, "ns"), run("BM_Gone", 1, 1, "s")}));
  const auto b =
      write_json("b", file({run("BM_Stage/1", 2600, 2500, "us"), run("BM_Fast", 0.5, 0.5, "ms"),
                            run("BM_Same", 5.2, 5.2, "ms"), run("BM_New", 3, 3, "ms")}));
  const auto r = studies::compare_benchmarks(a, b);
  ASSERT_EQ(r.rows.size(), 5u);
  EXPECT_EQ(r.rows[0].name, "BM_Stage/1");
  EXPECT_DOUBLE_EQ(r.rows[0].old_ms, 2.0);
  EXPECT_DOUBLE_EQ(r.rows[0].new_ms, 2.6);
  EXPECT_NEAR(r.rows[0].ratio, 1.3, 1e-12);
  EXPECT_EQ(r.rows[0].verdict, "slower");
  EXPECT_NEAR(r.rows[1].ratio, 0.5, 1e-12);
  EXPECT_EQ(r.rows[1].verdict, "faster");
  EXPECT_NEAR(r.rows[2].ratio, 1.04, 1e-12);  // within the default 10 %
  EXPECT_EQ(r.rows[2].verdict, "same");
  EXPECT_EQ(r.rows[3].verdict, "only old");
  EXPECT_EQ(r.rows[4].verdict, "only new");
  EXPECT_EQ(r.slower, 1);
  EXPECT_EQ(r.faster, 1);
  EXPECT_NE(r.table().find("1.300"), std::string::npos);

  // CPU time and a tighter threshold.
  studies::BenchCompareParams p;
  p.time = "cpu";
  p.threshold = 0.01;
  const auto c = studies::compare_benchmarks(a, b, p);
  EXPECT_NEAR(c.rows[0].ratio, 2.5 / 1.9, 1e-12);
  EXPECT_EQ(c.rows[2].verdict, "slower");
}

TEST(BenchCompare, MedianAggregateStandsForRepeatedBenchmark) {
  json reps = json::array();
  for (double t : {10.0, 30.0, 20.0}) reps.push_back(run("BM_X", t, t, "ms"));
  for (auto [agg, t] :
       {std::pair<const char*, double>{"mean", 20.0}, {"median", 20.0}, {"stddev", 10.0}}) {
    json j = run("BM_X_" + std::string(agg), t, t, "ms");
    j["run_name"] = "BM_X";
    j["run_type"] = "aggregate";
    j["aggregate_name"] = agg;
    reps.push_back(j);
  }
  const auto a = write_json("agg", file(reps));
  const auto b = write_json("single", file(json::array({run("BM_X", 25, 25, "ms")})));
  const auto r = studies::compare_benchmarks(a, b);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_DOUBLE_EQ(r.rows[0].old_ms, 20.0);
  EXPECT_NEAR(r.rows[0].ratio, 1.25, 1e-12);
}

TEST(BenchCompare, MalformedFilesAreClearErrors) {
  const auto good = write_json("good", file(json::array({run("BM", 1, 1, "ms")})));
  EXPECT_THROW(studies::compare_benchmarks(write_json("nobench", json{{"x", 1}}), good),
               InvalidInputError);
  EXPECT_THROW(studies::compare_benchmarks(good, write_json("empty", file(json::array()))),
               InvalidInputError);
  EXPECT_THROW(studies::compare_benchmarks(
                   good, write_json("unit", file(json::array({run("BM", 1, 1, "weeks")})))),
               InvalidInputError);
  EXPECT_THROW(studies::compare_benchmarks(good, "/nonexistent/bench.json"), IoError);
  const fs::path text = fs::temp_directory_path() / "rvbench-bench-text.json";
  std::ofstream(text) << "{not json";
  try {
    studies::compare_benchmarks(good, text);
    FAIL() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find(text.string()), std::string::npos);
  }
  studies::BenchCompareParams p;
  p.time = "wall";
  EXPECT_THROW(studies::compare_benchmarks(good, good, p), InvalidInputError);
}

}  // namespace
