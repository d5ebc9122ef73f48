// Symmetric Hausdorff of two ~20k-triangle meshes with a 0.05 mm bound
// (issue target: <= 0.5 s here). Run: build/tests/bench_metrics
#include <benchmark/benchmark.h>

#include "metrics/distance.h"
#include "phantoms/shapes.h"

using namespace rvbench;

static void BM_SymmetricHausdorff20k(benchmark::State& state) {
  // Two concentric ellipsoids meshed at 1 mm: about 20k triangles each.
  const auto a = phantoms::make_ellipsoid({Eigen::Vector3d(30, 26, 40), {}})->reference_mesh(1.4);
  const auto b = phantoms::make_ellipsoid({Eigen::Vector3d(31, 27, 41), {}})->reference_mesh(1.4);
  SurfaceDistanceParams p;
  p.hausdorff_bound_mm = 0.05;
  p.sample_spacing_mm = 2.0;
  for (auto _ : state) benchmark::DoNotOptimize(surface_distance(a, b, p).hausdorff_mm);
  state.counters["triangles_a"] = static_cast<double>(a.triangles.size());
  state.counters["triangles_b"] = static_cast<double>(b.triangles.size());
}
BENCHMARK(BM_SymmetricHausdorff20k)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
