#include "surface/smoothing.h"

#include <algorithm>
#include <span>
#include <vector>

#include "metrics/validity.h"
#include "rvbench/errors.h"

namespace rvbench::recon {
using Eigen::Vector3d;

namespace {
// Each vertex's neighbours, ascending and without repeats (the order the
// sums below run in), packed in one array.
struct OneRings {
  std::vector<int> first;  ///< Vertex i's neighbours are at [first[i], first[i + 1]).
  std::vector<int> at;
  std::span<const int> operator[](std::size_t i) const {
    return {at.data() + first[i], static_cast<std::size_t>(first[i + 1] - first[i])};
  }
};

OneRings one_rings(const TriangleMesh& mesh) {
  const std::size_t n = mesh.vertices.size();
  // Both directions of every edge, grouped by vertex with a counting sort.
  std::vector<int> count(n + 1, 0);
  for (const auto& t : mesh.triangles)
    for (int v : t) count[static_cast<std::size_t>(v) + 1] += 2;
  for (std::size_t i = 0; i < n; ++i) count[i + 1] += count[i];
  std::vector<int> slot(count.begin(), count.end() - 1), all(static_cast<std::size_t>(count[n]));
  for (const auto& t : mesh.triangles)
    for (std::size_t k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      all[static_cast<std::size_t>(slot[static_cast<std::size_t>(a)]++)] = b;
      all[static_cast<std::size_t>(slot[static_cast<std::size_t>(b)]++)] = a;
    }
  OneRings r;
  r.first.assign(n + 1, 0);
  r.at.reserve(all.size() / 2 + 1);
  for (std::size_t i = 0; i < n; ++i) {
    const auto b = all.begin() + count[i], e = all.begin() + count[i + 1];
    std::sort(b, e);
    r.at.insert(r.at.end(), b, std::unique(b, e));
    r.first[i + 1] = static_cast<int>(r.at.size());
  }
  return r;
}

void smooth(TriangleMesh& mesh, const HcSmoothingParams& p, const OneRings& nb,
            const std::vector<std::uint8_t>& fixed) {
  const std::size_t n = mesh.vertices.size();
  auto is_fixed = [&](std::size_t i) { return !fixed.empty() && fixed[i] != 0; };
  const std::vector<Vector3d> o = mesh.vertices;
  std::vector<Vector3d> q = mesh.vertices, pnew(n), b(n);
  for (int it = 0; it < p.iterations; ++it) {
    for (std::size_t i = 0; i < n; ++i) {
      if (nb[i].empty() || is_fixed(i)) {
        pnew[i] = q[i];
      } else {
        Vector3d s = Vector3d::Zero();
        for (int j : nb[i]) s += q[static_cast<std::size_t>(j)];
        pnew[i] = s / static_cast<double>(nb[i].size());
      }
      b[i] = pnew[i] - (p.alpha * o[i] + (1 - p.alpha) * q[i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (is_fixed(i)) {
        q[i] = o[i];
        continue;
      }
      Vector3d mean_b = Vector3d::Zero();
      for (int j : nb[i]) mean_b += b[static_cast<std::size_t>(j)];
      if (!nb[i].empty()) mean_b /= static_cast<double>(nb[i].size());
      q[i] = pnew[i] - (p.beta * b[i] + (1 - p.beta) * mean_b);
    }
  }
  mesh.vertices = q;
}

}  // namespace

void hc_laplacian_smooth(TriangleMesh& mesh, const HcSmoothingParams& p,
                         const std::vector<std::uint8_t>& fixed) {
  validate(p);
  if (!fixed.empty() && fixed.size() != mesh.vertices.size())
    throw InvalidInputError("HC smoothing: 'fixed' needs one entry per vertex");
  smooth(mesh, p, one_rings(mesh), fixed);
}

SmoothingStats hc_smooth_intersection_free(TriangleMesh& mesh, const HcSmoothingParams& p,
                                           int freeze_rings, int max_rounds) {
  validate(p);
  if (freeze_rings < 0 || max_rounds < 1)
    throw InvalidInputError("HC smoothing: freeze_rings >= 0 and max_rounds >= 1");
  SmoothingStats r;
  if (p.iterations == 0 || mesh.empty()) return r;
  const auto nb = one_rings(mesh);
  std::vector<std::uint8_t> fixed(mesh.vertices.size(), 0);
  HcSmoothingParams sp = p;
  // The previous pass and its intersecting pairs. A later pass moves only the
  // vertices near the newly frozen ones, so its pairs are the previous pairs
  // between faces it did not move plus a search near the faces it moved.
  TriangleMesh previous;
  std::vector<std::pair<int, int>> pairs;
  for (int rings = freeze_rings;; ++rings) {
    TriangleMesh trial = mesh;
    smooth(trial, sp, nb, fixed);
    ++r.rounds;
    ++r.self_intersection_checks;
    if (previous.empty()) {
      pairs = self_intersecting_face_pairs(trial);
    } else {
      std::vector<std::uint8_t> moved(trial.triangles.size(), 0);
      std::vector<int> changed;
      for (std::size_t f = 0; f < trial.triangles.size(); ++f) {
        for (int v : trial.triangles[f])
          if (trial.vertices[static_cast<std::size_t>(v)] !=
              previous.vertices[static_cast<std::size_t>(v)])
            moved[f] = 1;
        if (moved[f]) changed.push_back(static_cast<int>(f));
      }
      std::vector<std::pair<int, int>> next;
      for (const auto& pr : pairs)
        if (!moved[static_cast<std::size_t>(pr.first)] &&
            !moved[static_cast<std::size_t>(pr.second)])
          next.push_back(pr);
      if (!changed.empty()) {
        const auto near = self_intersecting_face_pairs_near(trial, changed);
        next.insert(next.end(), near.begin(), near.end());
      }
      std::sort(next.begin(), next.end());
      next.erase(std::unique(next.begin(), next.end()), next.end());
      pairs = std::move(next);
    }
    if (pairs.empty()) {
      mesh = std::move(trial);
      r.iterations = sp.iterations;
      break;
    }
    previous = std::move(trial);
    // Freeze the intersecting faces' vertices and `rings` rings around them.
    std::vector<int> frontier;
    for (const auto& [f, g] : pairs)
      for (int face : {f, g})
        for (int v : mesh.triangles[static_cast<std::size_t>(face)]) frontier.push_back(v);
    for (int v : frontier) fixed[static_cast<std::size_t>(v)] = 1;
    for (int ring = 0; ring < rings; ++ring) {
      std::vector<int> next;
      for (int v : frontier)
        for (int w : nb[static_cast<std::size_t>(v)])
          if (!fixed[static_cast<std::size_t>(w)]) {
            fixed[static_cast<std::size_t>(w)] = 1;
            next.push_back(w);
          }
      frontier = std::move(next);
    }
    if (r.rounds >= max_rounds) {
      sp.iterations /= 2;
      if (sp.iterations == 0) {
        r.iterations = 0;
        std::fill(fixed.begin(), fixed.end(), 0);
        break;
      }
    }
  }
  r.frozen_vertices = static_cast<int>(std::count(fixed.begin(), fixed.end(), 1));
  return r;
}

}  // namespace rvbench::recon
