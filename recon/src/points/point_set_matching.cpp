// Matching of neighbouring layers and the planar cuts across the stack
// (PointSetBuilder, points/point_set_builder.h).
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>

#include "points/correspondence.h"
#include "points/cut_planes.h"
#include "points/long_axis_extension.h"
#include "points/medial_axis.h"
#include "points/point_set_builder.h"
#include "points/sweep_interpolation.h"
#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

void PointSetBuilder::match_layers() {
  up_.resize(K_);
  down_.resize(K_);
  corr_up_.resize(K_);
  proximity_.resize(K_);
  branch_groups_.resize(K_);
  for (std::size_t k = 0; k < K_; ++k) {
    up_[k].assign(layers_[k].contours.size(), -1);
    down_[k].assign(layers_[k].contours.size(), -1);
    corr_up_[k].resize(layers_[k].contours.size());
  }
  for (std::size_t k = 0; k + 1 < K_; ++k) out_.gaps.push_back(match_gap(k));
}

void PointSetBuilder::pair(std::size_t k, std::size_t i, int j) {
  up_[k][i] = j;
  down_[k + 1][static_cast<std::size_t>(j)] = static_cast<int>(i);
  corr_up_[k][i] = correspond_contours(layers_[k].contours[i],
                                       layers_[k + 1].contours[static_cast<std::size_t>(j)],
                                       gap_of(k), corr_params_);
}

GapMatch PointSetBuilder::match_gap(std::size_t k) {
  const auto& A = layers_[k].contours;
  const auto& B = layers_[k + 1].contours;
  const std::size_t na = A.size(), nb = B.size();
  std::vector<std::vector<int>> adj(na + nb);
  for (std::size_t i = 0; i < na; ++i)
    for (std::size_t j = 0; j < nb; ++j)
      if (regions_overlap(A[i], B[j])) {
        adj[i].push_back(static_cast<int>(na + j));
        adj[na + j].push_back(static_cast<int>(i));
      }
  GapMatch gm;
  gm.lower_layer = static_cast<int>(k);
  std::vector<int> comp(na + nb, -1);
  for (std::size_t s = 0; s < na + nb; ++s) {
    if (comp[s] >= 0) continue;
    std::vector<int> todo{static_cast<int>(s)}, members;
    comp[s] = static_cast<int>(s);
    while (!todo.empty()) {
      const int x = todo.back();
      todo.pop_back();
      members.push_back(x);
      for (int y : adj[static_cast<std::size_t>(x)])
        if (comp[static_cast<std::size_t>(y)] < 0) {
          comp[static_cast<std::size_t>(y)] = static_cast<int>(s);
          todo.push_back(y);
        }
    }
    std::vector<int> ia, ib;
    for (int x : members)
      (x < static_cast<int>(na) ? ia : ib)
          .push_back(x < static_cast<int>(na) ? x : x - static_cast<int>(na));
    if (ia.size() == 1 && ib.size() == 1) {
      pair(k, static_cast<std::size_t>(ia[0]), ib[0]);
      ++gm.pairs;
    } else if (!ia.empty() && !ib.empty()) {
      branch_groups_[k].push_back({ia, ib});
      ++gm.branchings;
    }
  }
  // Proximity pairs among the contours that overlap nothing across the gap.
  const double reach =
      params_.proximity_match_fraction * (layers_[k + 1].position_mm - layers_[k].position_mm);
  auto lonely = [&](std::size_t x) { return adj[x].empty(); };
  auto gap_between = [&](const Polygon2& a, const Polygon2& c) {
    double d = 1e300;
    for (const auto& q : a) d = std::min(d, distance_to_boundary(q, c));
    return d;
  };
  std::vector<int> near_b(na, -1), near_count_b(nb, 0), near_a(nb, -1);
  std::vector<int> near_count_a(na, 0);
  if (reach > 0)
    for (std::size_t i = 0; i < na; ++i) {
      if (!lonely(i)) continue;
      for (std::size_t j = 0; j < nb; ++j) {
        if (!lonely(na + j) || gap_between(A[i], B[j]) > reach) continue;
        ++near_count_a[i];
        ++near_count_b[j];
        near_b[i] = static_cast<int>(j);
        near_a[j] = static_cast<int>(i);
      }
    }
  for (std::size_t i = 0; i < na; ++i) {
    const int j = near_b[i];
    if (near_count_a[i] != 1 || near_count_b[static_cast<std::size_t>(j)] != 1) continue;
    pair(k, i, j);
    proximity_[k].push_back(static_cast<int>(i));
    ++gm.pairs;
    ++gm.proximity_pairs;
  }
  for (std::size_t i = 0; i < na; ++i) gm.ends += lonely(i) && up_[k][i] < 0;
  for (std::size_t j = 0; j < nb; ++j) gm.ends += lonely(na + j) && down_[k + 1][j] < 0;
  return gm;
}

void PointSetBuilder::assign_cut_planes() {
  out_.cut_planes = detect_cut_planes(stack_, params_.cut_planes);
  std::erase_if(out_.cut_planes, [&](const CutPlane& cp) {
    return std::any_of(cp.chords.begin(), cp.chords.end(), [&](const Chord& ch) {
      const auto from_base = static_cast<std::size_t>(
          out_.base_is_first ? ch.layer : static_cast<int>(K_) - 1 - ch.layer);
      return 2 * from_base >= K_;
    });
  });
  cut_plane_of_.resize(K_);
  for (std::size_t k = 0; k < K_; ++k) cut_plane_of_[k].assign(layers_[k].contours.size(), -1);
  const double tol = 2 * params_.cut_planes.line_tolerance_mm;
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t pl = 0; pl < out_.cut_planes.size(); ++pl)
      for (std::size_t k = 0; k < K_; ++k) {
        const CutPlane& cp = out_.cut_planes[pl];
        const HalfPlane2 hp = half_plane_on_layer(cp, stack_, layers_[k].position_mm);
        for (std::size_t i = 0; i < layers_[k].contours.size(); ++i) {
          int& slot = cut_plane_of_[k][i];
          if (slot >= 0) continue;
          const bool chorded =
              std::any_of(cp.chords.begin(), cp.chords.end(), [&](const Chord& ch) {
                return ch.layer == static_cast<int>(k) && ch.contour == static_cast<int>(i);
              });
          // A partial plane's line crosses the other structure wherever it
          // runs: only contours with a chord on it are cut.
          if ((pass == 0 || cp.partial) && !chorded) continue;
          const Polygon2& c = layers_[k].contours[i];
          if (reach_beyond(c, hp) > -tol && reach_beyond(c, HalfPlane2{-hp.m, -hp.c}) > -tol)
            slot = static_cast<int>(pl);
        }
      }
}

}  // namespace rvbench::recon
