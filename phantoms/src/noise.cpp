#include "phantoms/noise.h"

#include <cmath>
#include <numbers>
#include <random>

#include "rvbench/errors.h"
#include "rvbench/polygon.h"

namespace rvbench::phantoms {

std::uint64_t derive_seed(std::uint64_t root, std::initializer_list<std::uint64_t> keys) {
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  std::uint64_t h = mix(root);
  for (auto k : keys) h = mix(h ^ mix(k + 0x632be59bd9b4e019ULL));
  return h;
}

double standard_normal(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

namespace {

// The slice's other regions of structure of contour c, where they are drawn
// (those before c already perturbed), the breath-hold shift included (mm).
std::vector<std::vector<Eigen::Vector2d>> other_regions(const Slice& slice, std::size_t c,
                                                        const Eigen::Vector2d& spacing_xy,
                                                        const Eigen::Vector2d& shift_mm) {
  std::vector<std::vector<Eigen::Vector2d>> others;
  for (std::size_t o = 0; o < slice.contours.size(); ++o) {
    if (o == c || slice.contours[o].structure != slice.contours[c].structure) continue;
    std::vector<Eigen::Vector2d> q;
    for (const auto& px : slice.contours[o].points_px)
      q.push_back(px.cwiseProduct(spacing_xy) + (o > c ? shift_mm : Eigen::Vector2d::Zero()));
    others.push_back(std::move(q));
  }
  return others;
}

// Contour c of `slice` (points `mm`, in mm) displaced along its normals by
// bias_mm plus a random Fourier series of p.radial_modes modes drawn from `rng`.
std::vector<Eigen::Vector2d> radial_perturbation(const Slice& slice, std::size_t c,
                                                 const std::vector<Eigen::Vector2d>& mm,
                                                 const Eigen::Vector2d& spacing_xy,
                                                 const Eigen::Vector2d& shift_mm,
                                                 const ObserverNoiseParams& p, double bias_mm,
                                                 std::mt19937_64& rng) {
  const std::size_t n = mm.size();
  const double mode_sd = p.radial_sd_mm / std::sqrt(static_cast<double>(p.radial_modes));
  const double total_sd = std::max(p.radial_sd_mm + std::abs(bias_mm), 1e-12);
  std::vector<double> a(static_cast<std::size_t>(p.radial_modes)), b(a.size());
  for (std::size_t m = 0; m < a.size(); ++m) {
    a[m] = mode_sd * standard_normal(rng);
    b[m] = mode_sd * standard_normal(rng);
  }
  std::vector<double> arc(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) arc[i + 1] = arc[i] + (mm[(i + 1) % n] - mm[i]).norm();
  double signed_area = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p0 = mm[i];
    const auto& p1 = mm[(i + 1) % n];
    signed_area += p0.x() * p1.y() - p0.y() * p1.x();
  }
  const double orient = signed_area >= 0 ? 1.0 : -1.0;
  const auto others = other_regions(slice, c, spacing_xy, shift_mm);
  auto overlaps_another = [&](const std::vector<Eigen::Vector2d>& m) {
    std::vector<Eigen::Vector2d> placed(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) placed[i] = m[i] + shift_mm;
    for (const auto& q : others)
      if (regions_overlap(placed, q)) return true;
    return false;
  };
  // An observer draws a simple contour, and keeps two regions of one
  // structure apart: the SD is capped at 15 % of the contour's equivalent
  // radius, and halved (up to 4 times) while the perturbed contour would
  // cross itself or another region of its structure; failing that it stays clean.
  const double equivalent_radius = std::sqrt(std::abs(0.5 * signed_area) / std::numbers::pi);
  double scale = std::min(1.0, 0.15 * equivalent_radius / total_sd);
  std::vector<Eigen::Vector2d> moved(n);
  for (int attempt = 0; attempt <= 4; ++attempt, scale *= 0.5) {
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d t = (mm[(i + 1) % n] - mm[(i + n - 1) % n]).normalized();
      const Eigen::Vector2d outward = orient * Eigen::Vector2d(t.y(), -t.x());
      const double u = arc[i] / arc[n];
      double d = bias_mm;
      for (std::size_t m = 0; m < a.size(); ++m) {
        const double w = 2 * std::numbers::pi * static_cast<double>(m + 1) * u;
        d += a[m] * std::cos(w) + b[m] * std::sin(w);
      }
      moved[i] = mm[i] + scale * d * outward;
    }
    if (find_self_intersection(moved).first < 0 && !overlaps_another(moved)) break;
    if (attempt == 4) moved = mm;
  }
  return moved;
}

// With probability p.basal_drop_probability the basal slice's contours are
// dropped (slices are ordered base first), when more than two are contoured.
void drop_basal_slice(std::vector<Slice>& slices, const ObserverNoiseParams& p, std::uint64_t seed,
                      std::uint64_t s, std::uint64_t f) {
  if (!(p.basal_drop_probability > 0)) return;
  std::mt19937_64 rng(derive_seed(seed, {3, s, f}));
  if (!(uniform01(rng) < p.basal_drop_probability)) return;
  int contoured = 0;
  for (const auto& sl : slices) contoured += sl.contours.empty() ? 0 : 1;
  if (contoured > 2)
    for (auto& sl : slices)
      if (!sl.contours.empty()) {
        sl.contours.clear();
        break;
      }
}

}  // namespace

void apply_observer_noise(std::vector<Slice>& slices, const ObserverNoiseParams& p,
                          std::uint64_t seed, int subject, int frame,
                          std::uint64_t first_slice_key) {
  if (p.radial_sd_mm < 0 || p.shift_sd_mm < 0 || p.bias_sd_mm < 0)
    throw InvalidInputError("noise: standard deviations must be >= 0");
  if (!(p.basal_drop_probability >= 0 && p.basal_drop_probability <= 1))
    throw InvalidInputError("noise: basal_drop_probability must lie in [0, 1]");
  if (p.radial_modes < 1) throw InvalidInputError("noise: radial_modes must be >= 1");
  const auto s = static_cast<std::uint64_t>(subject);
  const auto f = static_cast<std::uint64_t>(frame);
  std::mt19937_64 bias_rng(derive_seed(seed, {4, s}));
  const double bias_mm = p.bias_sd_mm * standard_normal(bias_rng);
  for (std::size_t k = 0; k < slices.size(); ++k) {
    auto& slice = slices[k];
    const Eigen::Vector2d spacing_xy(slice.geometry.pixel_spacing[1],
                                     slice.geometry.pixel_spacing[0]);
    // Per-slice breath-hold shift: the same in every frame.
    const std::uint64_t key = k + first_slice_key;
    std::mt19937_64 shift_rng(derive_seed(seed, {1, s, key}));
    // Two statements: the order in which a call's arguments are evaluated
    // is unspecified (g++ went right to left, clang++ left to right, so the
    // two builds drew different shifts). The first draw is y, as g++ did.
    const double shift_y = p.shift_sd_mm * standard_normal(shift_rng);
    const double shift_x = p.shift_sd_mm * standard_normal(shift_rng);
    const Eigen::Vector2d shift_mm(shift_x, shift_y);
    for (std::size_t c = 0; c < slice.contours.size(); ++c) {
      auto& pts = slice.contours[c].points_px;
      const std::size_t n = pts.size();
      std::vector<Eigen::Vector2d> mm(n);
      for (std::size_t i = 0; i < n; ++i) mm[i] = pts[i].cwiseProduct(spacing_xy);
      if (p.radial_sd_mm > 0 || bias_mm != 0) {
        std::mt19937_64 rng(derive_seed(seed, {2, s, f, key, c}));
        mm = radial_perturbation(slice, c, mm, spacing_xy, shift_mm, p, bias_mm, rng);
      }
      for (std::size_t i = 0; i < n; ++i) pts[i] = (mm[i] + shift_mm).cwiseQuotient(spacing_xy);
    }
  }
  drop_basal_slice(slices, p, seed, s, f);
}

}  // namespace rvbench::phantoms
