// The gate's rules (studies/gate.h): for each rule a run that passes and one
// degraded just past the rule that fails. The runs are folders written the
// way the runner writes them (cases/*.json, study.json, build.json,
// meshes/), so gate_metrics reads them as it reads a real run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "metrics/mesh_io.h"
#include "phantoms/shapes.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "studies/gate.h"
#include "studies/study.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace rvbench;
using namespace rvbench::studies;

namespace {

CaseResult phantom_case(const std::string& variant, int frame, double error_percent) {
  char key[96];
  std::snprintf(key, sizeof key, "s/%s/%03d/graph-cut", variant.c_str(), frame);
  CaseResult c;
  c.key = key;
  c.subject = "s";
  c.variant = variant;
  c.method = "graph-cut";
  c.frame = frame;
  const double truth = frame == 0 ? 150.0 : 60.0;
  c.volume_ml = truth * (1 + error_percent / 100);
  c.truth = TruthComparison{truth, *c.volume_ml - truth, error_percent};
  c.surface = SurfaceDistanceResult{0.9 + frame, 0.16 + 0.01 * frame, 0.45, 0.05, std::nullopt};
  c.mesh = MeshMeasures{true, "", 0, 12000, 0.71 + 0.01 * frame, 12.5, {}, {}};
  return c;
}

// A run folder of study `study` holding `cases` (one case file per case)
// and, when given, one saved surface.
struct RunFolder {
  fs::path dir;
  std::vector<CaseResult> cases;
  std::string study = "gate";
  json build = {{"compiler", "GNU 12.2.0"}, {"build_type", "Release"}, {"sanitizers", "none"}};
  const TriangleMesh* mesh = nullptr;

  void write() const {
    fs::remove_all(dir);
    fs::create_directories(dir / "cases");
    write_file_atomically(dir / "study.json", json{{"name", study}}.dump());
    write_file_atomically(dir / "build.json", json{{"build_id", "x"}, {"build", build}}.dump());
    for (std::size_t k = 0; k < cases.size(); ++k)
      write_file_atomically(dir / "cases" / (std::to_string(k) + ".json"),
                            json{{"cases", json::array({cases[k]})}}.dump());
    if (mesh) {
      fs::create_directories(dir / "meshes");
      write_mesh(dir / "meshes" / "real_in_000_graph-cut.vtp", *mesh);
    }
  }
};

class Gate : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("rvbench-gate-" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    base_.dir = root_ / "base";
    base_.cases = {phantom_case("a", 0, -0.2), phantom_case("a", 1, 0.1),
                   phantom_case("b", 0, -0.4), phantom_case("b", 1, -0.3)};
    sphere_ = phantoms::make_shape("ellipsoid", json::object())->reference_mesh(2.0);
    base_.mesh = &sphere_;
    base_.write();
    baseline_ = make_baseline({gate_metrics(base_.dir)}, {base_.dir}, root_ / "meshes");
  }
  void TearDown() override { fs::remove_all(root_); }

  // The gate on `now` (written first) against the baseline of SetUp.
  GateResult gate(const RunFolder& now) const {
    now.write();
    return run_gate(baseline_, {gate_metrics(now.dir)}, {now.dir}, root_ / "meshes");
  }
  RunFolder current() const {
    RunFolder r = base_;
    r.dir = root_ / "now";
    return r;
  }
  // The failing lines' metrics.
  static std::vector<std::string> failed(const GateResult& r) {
    std::vector<std::string> out;
    for (const auto& l : r.lines)
      if (!l.passed) out.push_back(l.configuration + " " + l.metric);
    return out;
  }

  fs::path root_;
  RunFolder base_;
  TriangleMesh sphere_;
  json baseline_;
};

// The failing lines, as a sorted list to compare with the expected ones.
std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

TEST_F(Gate, UnchangedRunPassesAndEveryMetricIsCompared) {
  const GateResult r = gate(current());
  EXPECT_TRUE(r.passed()) << r.table();
  // Per configuration: cases, failed, volumes, bias, |error|, three
  // distances, validity, genus, angle share; and the saved surface's
  // validity and distance.
  EXPECT_EQ(r.lines.size(), 2u * 11u + 2u) << r.table(true);
}

TEST_F(Gate, LastDigitNoisePassesAndAnythingMoreFails) {
  // 17 significant digits are written: a relative 1e-12 is rounding; 1e-8
  // is a real change, however small.
  RunFolder r = current();
  *r.cases[0].volume_ml *= 1 + 1e-12;
  r.cases[0].truth->error_percent *= 1 + 1e-12;
  EXPECT_TRUE(gate(r).passed()) << gate(r).table();
  r.cases[0].surface->mean_mm *= 1 + 1e-8;
  EXPECT_EQ(sorted(failed(gate(r))), sorted({"s/a/graph-cut mean_distance_mm"}));
}

TEST_F(Gate, HalfAPercentBiasFails) {
  // Both frames of configuration b 0.5 % lower: its bias and |error| move.
  // Pooled over both configurations, |error| would hide part of it.
  RunFolder r = current();
  for (auto& c : r.cases)
    if (c.variant == "b") {
      *c.volume_ml *= 0.995;
      c.truth->error_percent = 100 * (*c.volume_ml / c.truth->truth_ml - 1);
    }
  const GateResult g = gate(r);
  EXPECT_EQ(sorted(failed(g)),
            sorted({"s/b/graph-cut volume_bias_percent",
                    "s/b/graph-cut mean_abs_volume_error_percent", "s/b/graph-cut volumes_ml"}));
  for (const auto& l : g.lines) {
    if (l.metric == "volume_bias_percent" && !l.passed) {
      EXPECT_EQ(l.direction, GateDirection::Worse);
    }
  }
}

TEST_F(Gate, ABiasTowardZeroIsStillAChange) {
  // Better numbers fail too: a change of the method is recorded by an update.
  RunFolder r = current();
  r.cases[2].truth->error_percent = 0;
  *r.cases[2].volume_ml = r.cases[2].truth->truth_ml;
  const GateResult g = gate(r);
  EXPECT_FALSE(g.passed());
  for (const auto& l : g.lines) {
    if (l.metric == "volume_bias_percent" && !l.passed) {
      EXPECT_EQ(l.direction, GateDirection::Better);
    }
  }
}

TEST_F(Gate, SurfaceOffsetFails) {
  // The saved surface 0.05 mm outward fails; 1e-7 mm (below the tolerance)
  // passes.
  TriangleMesh moved = sphere_;
  for (auto& v : moved.vertices) v += 1e-7 * v.normalized();
  RunFolder r = current();
  r.mesh = &moved;
  EXPECT_TRUE(gate(r).passed()) << gate(r).table();
  for (auto& v : moved.vertices) v += 0.05 * v.normalized();
  const GateResult g = gate(r);
  EXPECT_EQ(sorted(failed(g)), sorted({"real_in_000_graph-cut mesh_distance_mm"}));
  EXPECT_NE(g.table().find("Hausdorff 0.05"), std::string::npos) << g.table();
}

TEST_F(Gate, LostCaseFails) {
  RunFolder r = current();
  CaseResult& c = r.cases[3];
  c.status = CaseStatus::Failed;
  c.error = "no surface";
  c.volume_ml.reset();
  c.truth.reset();
  c.surface.reset();
  c.mesh.reset();
  const auto f = failed(gate(r));
  EXPECT_NE(std::find(f.begin(), f.end(), "s/b/graph-cut failed_cases"), f.end());
}

TEST_F(Gate, NonManifoldSurfaceFails) {
  TriangleMesh broken = sphere_;
  broken.triangles.push_back(broken.triangles.front());
  RunFolder r = current();
  r.mesh = &broken;
  const auto f = failed(gate(r));
  EXPECT_NE(std::find(f.begin(), f.end(), "real_in_000_graph-cut mesh_valid"), f.end());
}

TEST_F(Gate, InvalidCaseFails) {
  RunFolder r = current();
  r.cases[1].mesh->valid = false;
  r.cases[1].mesh->defects = "2 non-manifold edges";
  EXPECT_EQ(sorted(failed(gate(r))), sorted({"s/a/graph-cut valid_percent"}));
}

TEST_F(Gate, MissingOrExtraConfigurationFails) {
  RunFolder r = current();
  r.cases.pop_back();
  r.cases.pop_back();  // configuration b gone
  CaseResult extra = phantom_case("a", 0, -0.2);
  extra.method = "other";
  extra.key = "s/a/000/other";
  r.cases.push_back(extra);
  EXPECT_EQ(sorted(failed(gate(r))),
            sorted({"s/b/graph-cut configuration", "s/a/other configuration"}));
}

TEST_F(Gate, AngleShareMayRiseWhenTheRuleSaysSo) {
  baseline_["rules"]["share_min_angle_30_percent"] = {{"may_improve", true}};
  RunFolder r = current();
  r.cases[0].mesh->share_min_angle_30 += 0.01;
  EXPECT_TRUE(gate(r).passed()) << gate(r).table();
  r.cases[0].mesh->share_min_angle_30 -= 0.02;
  EXPECT_EQ(sorted(failed(gate(r))), sorted({"s/a/graph-cut share_min_angle_30_percent"}));
}

TEST_F(Gate, WallTimesAreShownNotGated) {
  write_file_atomically(base_.dir / "timings.csv",
                        "key,method,time_ms\ns/a/000/graph-cut,graph-cut,5\n");
  baseline_ = make_baseline({gate_metrics(base_.dir)}, {base_.dir}, root_ / "meshes");
  RunFolder r = current();
  r.write();
  write_file_atomically(r.dir / "timings.csv",
                        "key,method,time_ms\ns/a/000/graph-cut,graph-cut,9\n");
  const GateResult g = run_gate(baseline_, {gate_metrics(r.dir)}, {r.dir}, root_ / "meshes");
  EXPECT_TRUE(g.passed()) << g.table(true);
  EXPECT_NE(g.table(true).find("median_time_ms: 5 -> 9"), std::string::npos) << g.table(true);
}

TEST_F(Gate, OtherStudyOrBuildIsRefusedNamingBoth) {
  RunFolder r = current();
  r.study = "method-comparison";
  try {
    gate(r);
    FAIL() << "a run of another study passed";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("'method-comparison'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("gate"), std::string::npos);
  }
  r = current();
  r.build["sanitizers"] = "address,undefined";
  try {
    gate(r);
    FAIL() << "a run of another build configuration passed";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("address,undefined"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("\"none\""), std::string::npos);
  }
}

TEST_F(Gate, MalformedBaselineIsRefused) {
  EXPECT_THROW(
      run_gate(json{{"format", "rvbench-gate-baseline"}, {"version", 1}}, {}, {}, root_ / "meshes"),
      InvalidInputError);
}
