// Per-frame cost of the method at paper resolution (8 mm slices, 1.46 mm
// pixels, exact crescent contours) at 1x, 2x and 4x point density, with the
// stages as counters (ms per frame). Run: build/tests/bench_recon
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "dense_contours.h"
#include "frame_stages.h"
#include "phantoms/phantom.h"
#include "recon/allocator.h"
#include "recon/baselines/disc_summation.h"
#include "recon/baselines/shape_based.h"
#include "recon/baselines/voxel_contours.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "studies/study.h"
#include "test_paths.h"

using namespace rvbench;

namespace {
// One frame of a phantom family at the defaults (8 mm slices, 1.46 mm
// pixels, exact contours).
ContourSet one_frame(const char* family, const phantoms::Subject& subject) {
  phantoms::PhantomSpec spec;
  spec.family = family;
  spec.motion.frames = 1;
  return phantoms::generate_series(spec, subject).contours;
}

// The benchmark crescent, 150 mL.
const ContourSet& crescent() {
  static const ContourSet set = one_frame("crescent-rv", {"bench", 'F', 30, 1.6, 900, 150, 60});
  return set;
}

// The RV with its outflow tract at its own size: a branching, a tract
// rising through the body's valve plane (partial cut planes), the hardest
// part-1 case of the phantoms.
const ContourSet& outflow() {
  static const ContourSet set = one_frame("rv-outflow", {"bench", 'F', 30, 1.6, 900, 0, 0});
  return set;
}

// The paper-cohort study (studies/paper-cohort.json) and its subjects'
// series with the study's own contours, generated once for all cohort
// benchmarks.
struct Cohort {
  studies::Study study;
  std::vector<phantoms::PhantomSeries> series;
  recon::ReconParams params;
};
const Cohort& cohort() {
  static const Cohort c = [] {
    Cohort out{
        studies::read_study(test_paths::source_dir() + "/studies/paper-cohort.json"), {}, {}};
    for (std::size_t k = 0; k < out.study.subjects.size(); ++k)
      out.series.push_back(phantoms::generate_series(out.study.variants.at(0).spec,
                                                     out.study.subjects[k], static_cast<int>(k)));
    out.params = *studies::graph_cut_params(out.study.methods.at(0));
    return out;
  }();
  return c;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

static void BM_WholeFrame(benchmark::State& state) {
  recon::ReconParams p;
  const double density = static_cast<double>(state.range(0));
  p.stack.resample_spacing_mm = 1.5 / std::sqrt(density);
  p.points.layer_spacing_mm = 1.5 / std::sqrt(density);
  recon::StageTimings sum;
  int n = 0;
  for (auto _ : state) {
    const auto r = recon::reconstruct_frame(crescent(), 0, p);
    benchmark::DoNotOptimize(r.volume_ml);
    const auto& t = r.timings;
    sum.points_ms += t.points_ms;
    sum.delaunay_ms += t.delaunay_ms;
    sum.graph_ms += t.graph_ms;
    sum.maxflow_ms += t.maxflow_ms;
    sum.extract_ms += t.extract_ms;
    sum.smooth_ms += t.smooth_ms;
    sum.remesh_ms += t.remesh_ms;
    sum.validity_ms += t.validity_ms;
    ++n;
  }
  state.counters["points_ms"] = sum.points_ms / n;
  state.counters["delaunay_ms"] = sum.delaunay_ms / n;
  state.counters["graph_ms"] = sum.graph_ms / n;
  state.counters["maxflow_ms"] = sum.maxflow_ms / n;
  state.counters["extract_ms"] = sum.extract_ms / n;
  state.counters["smooth_ms"] = sum.smooth_ms / n;
  state.counters["remesh_ms"] = sum.remesh_ms / n;
  state.counters["validity_ms"] = sum.validity_ms / n;
}
BENCHMARK(BM_WholeFrame)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

// The peers beside the graph cut on the same frame (the benchmark crescent,
// 8 mm, exact contours), each with its documented defaults: 0 graph cut,
// 1 voxel-contours, 2 shape-based, 3 disc summation.
static void BM_Peers(benchmark::State& state) {
  const auto& set = crescent();
  const auto& frame = set.frames.at(0);
  const recon::ReconParams params;
  double ml = 0;
  for (auto _ : state) {
    switch (state.range(0)) {
      case 0:
        ml = recon::reconstruct_frame(set, 0, params).volume_ml;
        break;
      case 1:
        ml = recon::voxel_contours_surface(frame, set.source).volume_ml;
        break;
      case 2:
        ml = recon::shape_based_surface(frame, set.source).volume_ml;
        break;
      default:
        ml = recon::disc_summation_volume(frame).volume_ml;
        break;
    }
    benchmark::DoNotOptimize(ml);
  }
  static const char* names[] = {"graph-cut", "voxel-contours", "shape-based", "disc-summation"};
  state.SetLabel(names[state.range(0)]);
  state.counters["volume_ml"] = ml;
}
BENCHMARK(BM_Peers)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();

// Short-axis contours alone (0) against short- and long-axis together (1)
// on the benchmark crescent with three long-axis planes at 0, 60 and 120
// degrees: the same input, stack.long_axis off and on; stages as counters.
static void BM_LongAxis(benchmark::State& state) {
  static const ContourSet set = [] {
    phantoms::PhantomSpec spec;
    spec.family = "crescent-rv";
    spec.motion.frames = 1;
    spec.long_axis.angles_deg = {0, 60, 120};
    return phantoms::generate_series(spec, {"bench", 'F', 30, 1.6, 900, 150, 60}).contours;
  }();
  recon::ReconParams params;
  params.stack.long_axis = state.range(0) == 1;
  recon::StageTimings sum;
  double ml = 0;
  int n = 0;
  for (auto _ : state) {
    const auto r = recon::reconstruct_frame(set, 0, params);
    ml = r.volume_ml;
    sum.points_ms += r.timings.points_ms;
    sum.delaunay_ms += r.timings.delaunay_ms;
    sum.graph_ms += r.timings.graph_ms;
    sum.maxflow_ms += r.timings.maxflow_ms;
    ++n;
  }
  state.SetLabel(state.range(0) == 1 ? "sa+lax" : "sa-only");
  state.counters["volume_ml"] = ml;
  state.counters["points_ms"] = sum.points_ms / n;
  state.counters["delaunay_ms"] = sum.delaunay_ms / n;
  state.counters["graph_ms"] = sum.graph_ms / n;
  state.counters["maxflow_ms"] = sum.maxflow_ms / n;
}
BENCHMARK(BM_LongAxis)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Contours of any density (issue 37): three oblique slices whose contours
// hold range(0) points each, from the JSON text to the surface (parse,
// validation, stack and thinning, points, cut, smoothing, remeshing, disc
// summation). range(1): 0 the ellipse, 1 the D (a straight run for the
// planar-cut detector). Target: 200,000 points in under 2 s.
static void BM_DenseContours(benchmark::State& state) {
  const auto shape =
      state.range(1) == 0 ? test_support::DenseShape::Ellipse : test_support::DenseShape::D;
  const std::string text = recon::contours_to_json(
      test_support::dense_contour_set(shape, static_cast<int>(state.range(0))));
  double stack_ms = 0, points_ms = 0;
  int n = 0;
  for (auto _ : state) {
    const ContourSet set = recon::parse_contours_json(text, "dense.json");
    const auto r = recon::reconstruct_frame(set, 0);
    benchmark::DoNotOptimize(r.volume_ml);
    stack_ms += r.timings.stack_ms;
    points_ms += r.timings.points_ms;
    ++n;
  }
  state.counters["stack_ms"] = stack_ms / n;
  state.counters["points_ms"] = points_ms / n;
  state.counters["json_MB"] = static_cast<double>(text.size()) / 1e6;
}
BENCHMARK(BM_DenseContours)
    ->ArgsProduct({{1000, 10000, 200000}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

static void BM_PointSetStages(benchmark::State& state) {
  // Part 1 (stack, matching, interpolation, extrapolation): target < 50 ms
  // per frame. Arg 0: the default, which interpolates this crescent's three
  // basal gaps across its valve plane (points.cut_planes); 1: those gaps by
  // the sweep instead (points.sweep_slope 2, cut planes off); 2: along the
  // correspondence only (both off); 3: the RV-with-outflow phantom with the
  // defaults.
  recon::ReconParams p;
  const int arg = static_cast<int>(state.range(0));
  if (arg == 1 || arg == 2) p.points.cut_planes.enabled = false;
  if (arg == 1) p.points.sweep_slope = 2;
  const ContourSet& set = arg == 3 ? outflow() : crescent();
  state.SetLabel(arg == 0   ? "cut planes"
                 : arg == 1 ? "sweep"
                 : arg == 2 ? "correspondence"
                            : "rv-outflow");
  for (auto _ : state) benchmark::DoNotOptimize(recon::frame_point_sets(set, 0, p).size());
}
BENCHMARK(BM_PointSetStages)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();

// The measure: the median wall time per frame over a cardiac cycle
// at paper resolution, one frame at a time on one core. Arg k: subject k of
// the paper-cohort study (studies/paper-cohort.json: Table I, 25 frames,
// 8 mm slices, 1.46 mm pixels, its contouring noise), whose contours are
// the study's own. Counters: the median frame and the median of each stage.
static void BM_CohortCycle(benchmark::State& state) {
  const Cohort& c = cohort();
  const auto k = static_cast<std::size_t>(state.range(0));
  const auto& series = c.series.at(k);
  const recon::ReconParams& params = c.params;
  std::vector<double> total, points, delaunay, graph, extract, smooth, remesh, slices;
  for (auto _ : state) {
    for (const auto& frame : series.contours.frames) {
      const auto r = recon::reconstruct_frame(series.contours, frame.index, params);
      benchmark::DoNotOptimize(r.volume_ml);
      slices.push_back(r.contoured_slices);
      total.push_back(r.timings.total_ms);
      points.push_back(r.timings.points_ms);
      delaunay.push_back(r.timings.delaunay_ms);
      graph.push_back(r.timings.graph_ms + r.timings.maxflow_ms);
      extract.push_back(r.timings.extract_ms);
      smooth.push_back(r.timings.smooth_ms);
      remesh.push_back(r.timings.remesh_ms);
    }
  }
  state.SetLabel(c.study.subjects.at(k).id);
  state.counters["frames"] = static_cast<double>(total.size());
  state.counters["slices"] = median(slices);
  state.counters["median_frame_ms"] = median(total);
  state.counters["max_frame_ms"] =
      total.empty() ? 0.0 : *std::max_element(total.begin(), total.end());
  state.counters["points_ms"] = median(points);
  state.counters["delaunay_ms"] = median(delaunay);
  state.counters["graph_ms"] = median(graph);
  state.counters["extract_ms"] = median(extract);
  state.counters["smooth_ms"] = median(smooth);
  state.counters["remesh_ms"] = median(remesh);
}
BENCHMARK(BM_CohortCycle)
    ->DenseRange(0, 9)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The issue states paper resolution as "about 10 short-axis slices"; the
// cohort's frames have 7-16 contoured slices (median 12), and the cost grows
// with the surface. Args (lo, hi): every frame of the ten subjects with lo
// to hi contoured short-axis slices (RV), one at a time; the median frame
// and its stages, so the cost at the slice count is read directly.
static void BM_CohortAtSlices(benchmark::State& state) {
  const Cohort& c = cohort();
  const auto lo = static_cast<int>(state.range(0)), hi = static_cast<int>(state.range(1));
  state.SetLabel(lo == hi ? std::to_string(lo) + " slices"
                          : std::to_string(lo) + "-" + std::to_string(hi) + " slices");
  std::vector<double> total, delaunay, remesh;
  for (auto _ : state) {
    for (const auto& series : c.series) {
      for (const auto& frame : series.contours.frames) {
        const int n = recon::disc_summation_volume(frame).contoured_slices;
        if (n < lo || n > hi) continue;
        const auto r = recon::reconstruct_frame(series.contours, frame.index, c.params);
        benchmark::DoNotOptimize(r.volume_ml);
        total.push_back(r.timings.total_ms);
        delaunay.push_back(r.timings.delaunay_ms);
        remesh.push_back(r.timings.remesh_ms);
      }
    }
  }
  state.counters["frames"] = static_cast<double>(total.size());
  state.counters["median_frame_ms"] = median(total);
  state.counters["delaunay_ms"] = median(delaunay);
  state.counters["remesh_ms"] = median(remesh);
}
BENCHMARK(BM_CohortAtSlices)
    ->Args({9, 11})
    ->Args({10, 10})
    ->Args({12, 12})
    ->Args({14, 14})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// What point density buys in speed (issue 4's 0.25 s per frame): the
// graph-cut methods of studies/density.json (the defaults, then coarser
// point sets with two remeshing passes; that study gives their accuracy on
// phantoms) on every fifth frame of the ten cohort subjects. The settings
// run one after the other on each frame, so that the machine's drift in
// speed (20-50 % within minutes here) hits them alike; each counter
// <method>_ratio is the median over frames of that method's time over the
// first method's (the defaults) on the same frame.
static void BM_CohortDensity(benchmark::State& state) {
  const Cohort& c = cohort();
  std::vector<studies::Method> methods;
  for (const auto& m :
       studies::read_study(test_paths::source_dir() + "/studies/density.json").methods)
    if (studies::graph_cut_params(m)) methods.push_back(m);
  if (methods.empty()) {
    state.SkipWithError("studies/density.json has no graph-cut method");
    return;
  }
  std::vector<std::vector<double>> total(methods.size()), ratio(methods.size());
  for (auto _ : state) {
    for (const auto& series : c.series) {
      for (const auto& frame : series.contours.frames) {
        if (frame.index % 5 != 0) continue;
        double first = 0;
        for (std::size_t s = 0; s < methods.size(); ++s) {
          const auto r = recon::reconstruct_frame(series.contours, frame.index,
                                                  *studies::graph_cut_params(methods[s]));
          benchmark::DoNotOptimize(r.volume_ml);
          if (s == 0) first = r.timings.total_ms;
          total[s].push_back(r.timings.total_ms);
          if (s > 0) ratio[s].push_back(r.timings.total_ms / first);
        }
      }
    }
  }
  state.counters["frames"] = static_cast<double>(total[0].size());
  for (std::size_t s = 0; s < methods.size(); ++s) {
    state.counters[methods[s].name + "_ms"] = median(total[s]);
    if (s > 0) state.counters[methods[s].name + "_ratio"] = median(ratio[s]);
  }
}
BENCHMARK(BM_CohortDensity)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// As the rvbench program does: frames reuse each other's freed memory.
int main(int argc, char** argv) {
  recon::retain_freed_memory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
