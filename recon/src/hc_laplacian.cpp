#include <algorithm>
#include <vector>

#include "metrics/errors.h"
#include "recon/smoothing.h"

namespace rvbench::recon {
using Eigen::Vector3d;

void hc_laplacian_smooth(TriangleMesh& mesh, const HcSmoothingParams& p) {
  if (p.iterations < 0) throw InvalidInputError("HC smoothing: iterations must be >= 0");
  if (!(p.alpha >= 0 && p.alpha <= 1) || !(p.beta >= 0 && p.beta <= 1))
    throw InvalidInputError("HC smoothing: alpha and beta must lie in [0, 1]");
  const std::size_t n = mesh.vertices.size();
  std::vector<std::vector<int>> nb(n);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      nb[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])].push_back(t[static_cast<std::size_t>((k + 1) % 3)]);
      nb[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])].push_back(t[static_cast<std::size_t>(k)]);
    }
  for (auto& l : nb) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  const std::vector<Vector3d> o = mesh.vertices;
  std::vector<Vector3d> q = mesh.vertices, pnew(n), b(n);
  for (int it = 0; it < p.iterations; ++it) {
    for (std::size_t i = 0; i < n; ++i) {
      if (nb[i].empty()) {
        pnew[i] = q[i];
      } else {
        Vector3d s = Vector3d::Zero();
        for (int j : nb[i]) s += q[static_cast<std::size_t>(j)];
        pnew[i] = s / static_cast<double>(nb[i].size());
      }
      b[i] = pnew[i] - (p.alpha * o[i] + (1 - p.alpha) * q[i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      Vector3d mean_b = Vector3d::Zero();
      for (int j : nb[i]) mean_b += b[static_cast<std::size_t>(j)];
      if (!nb[i].empty()) mean_b /= static_cast<double>(nb[i].size());
      q[i] = pnew[i] - (p.beta * b[i] + (1 - p.beta) * mean_b);
    }
  }
  mesh.vertices = q;
}

}  // namespace rvbench::recon
