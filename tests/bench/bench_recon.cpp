// Per-frame cost of the method at paper resolution (8 mm slices, 1.46 mm
// pixels, exact crescent contours) at 1x, 2x and 4x point density, with the
// stages as counters (ms per frame). Run: build/tests/bench_recon
#include <benchmark/benchmark.h>

#include "phantoms/phantom.h"
#include "recon/allocator.h"
#include "recon/reconstruct.h"

using namespace rvbench;

namespace {
const recon::ContourSet& crescent() {
  static const recon::ContourSet set = [] {
    phantoms::PhantomSpec spec;
    spec.family = "crescent-rv";
    spec.motion.frames = 1;
    return phantoms::generate_series(spec, phantoms::Subject{"bench", 'F', 30, 1.6, 900, 150, 60}).contours;
  }();
  return set;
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

static void BM_PointSetStages(benchmark::State& state) {
  // Part 1 (stack, matching, interpolation, extrapolation): target < 50 ms
  // per frame. Arg 0: the default, which interpolates this crescent's three
  // basal gaps across its valve plane (points.cut_planes); 1: those gaps by
  // the sweep instead (points.sweep_slope 2, cut planes off); 2: along the
  // correspondence only (both off).
  recon::ReconParams p;
  if (state.range(0) >= 1) p.points.cut_planes.enabled = false;
  if (state.range(0) == 1) p.points.sweep_slope = 2;
  state.SetLabel(state.range(0) == 0 ? "cut planes" : state.range(0) == 1 ? "sweep" : "correspondence");
  for (auto _ : state) benchmark::DoNotOptimize(recon::frame_point_sets(crescent(), 0, p).size());
}
BENCHMARK(BM_PointSetStages)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// As the rvbench program does: frames reuse each other's freed memory.
int main(int argc, char** argv) {
  recon::retain_freed_memory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
