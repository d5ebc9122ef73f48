// Surface distances of two ~20k-triangle meshes: the whole surface_distance
// (Hausdorff with a 0.05 mm bound plus 2 mm area-sample statistics) and the
// symmetric Hausdorff distance alone (issue target: <= 0.5 s here).
// Run: build/tests/bench_metrics
#include <benchmark/benchmark.h>

#include <cmath>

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

// The target: the symmetric Hausdorff distance alone (both
// directions, 0.05 mm bound), on two threads (arg 1) or one (arg 0), from
// the ellipsoid 30/26/40 mm to one with semi-axes `b_axes`.
static void hausdorff_only(benchmark::State& state, const Eigen::Vector3d& b_axes) {
  const auto a = phantoms::make_ellipsoid({Eigen::Vector3d(30, 26, 40), {}})->reference_mesh(1.4);
  const auto b = phantoms::make_ellipsoid({b_axes, {}})->reference_mesh(1.4);
  HausdorffDistance h;
  for (auto _ : state)
    benchmark::DoNotOptimize(h = hausdorff_distance(a, b, 0.05, state.range(0) == 1));
  state.counters["hausdorff_mm"] = h.hausdorff_mm;
  state.counters["evaluated_points"] = static_cast<double>(h.evaluated_points);
  state.counters["triangles_a"] = static_cast<double>(a.triangles.size());
  state.counters["triangles_b"] = static_cast<double>(b.triangles.size());
}

// Concentric ellipsoids 1 mm apart everywhere are the algorithm's worst case:
// every triangle is near the maximum, so none can be culled.
static void BM_HausdorffOnly20k(benchmark::State& state) {
  hausdorff_only(state, Eigen::Vector3d(31, 27, 41));
}
BENCHMARK(BM_HausdorffOnly20k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Two shapes whose gap varies (0 to 2 mm, as a reconstruction against its
// truth) are the usual case.
static void BM_HausdorffOnly20kVaryingGap(benchmark::State& state) {
  hausdorff_only(state, Eigen::Vector3d(32, 26, 39));
}
BENCHMARK(BM_HausdorffOnly20kVaryingGap)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// What a study computes for each ED/ES frame of a crescent phantom: the
// truth's 1 mm surface samples, then surface_distance_to_truth from a
// 1.5 mm mesh of the same shape (1 mm samples), whose exact distances call
// Solid::closest_surface_point about 10^5 times.
static void BM_DistanceToCrescentTruth(benchmark::State& state) {
  const auto shape = phantoms::make_crescent_rv({});
  const auto measured = shape->reference_mesh(1.5);
  SurfaceDistanceParams params;
  params.sample_spacing_mm = 1.0;  // the studies' default
  SurfaceDistance d;
  for (auto _ : state) {
    const auto samples = shape->surface_samples(1.0);
    d = surface_distance_to_truth(
        measured,
        [&](const Eigen::Vector3d& x) {
          return shape->closest_surface_point(x).signed_distance_mm;
        },
        shape->distance_bound_mm(), samples, std::sqrt(3.0), params);
  }
  state.counters["hausdorff_mm"] = d.hausdorff_mm;
  state.counters["samples"] = d.samples;
}
BENCHMARK(BM_DistanceToCrescentTruth)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
