#pragma once
// The output surface checked apart from the pipeline's own check
// (reconstruct_frame throws when its check fails, so its result's validity
// is always true): metrics' check_validity, and the topology counted here.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <utility>

#include "metrics/validity.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::test_support {

/// A ventricle's surface: check_validity passes (closed, manifold, outward,
/// free of self-intersections), every edge has exactly two triangles, every
/// vertex is used, and Euler's formula gives a sphere (V - E + F = 2: one
/// component of genus 0).
inline ::testing::AssertionResult is_closed_sphere(const TriangleMesh& m) {
  const MeshValidity v = check_validity(m);
  if (!v.valid()) return ::testing::AssertionFailure() << "check_validity: " << v.summary();
  std::map<std::pair<int, int>, int> edges;
  std::vector<char> used(m.vertices.size(), 0);
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      ++edges[{std::min(a, b), std::max(a, b)}];
      used[static_cast<std::size_t>(a)] = 1;
    }
  for (const auto& [e, n] : edges)
    if (n != 2)
      return ::testing::AssertionFailure()
             << "edge " << e.first << "-" << e.second << " has " << n << " triangles";
  if (std::count(used.begin(), used.end(), 0) > 0)
    return ::testing::AssertionFailure() << "unused vertices";
  const long chi = static_cast<long>(m.vertices.size()) - static_cast<long>(edges.size()) +
                   static_cast<long>(m.triangles.size());
  if (chi != 2) return ::testing::AssertionFailure() << "Euler characteristic " << chi << ", not 2";
  return ::testing::AssertionSuccess();
}

}  // namespace rvbench::test_support
