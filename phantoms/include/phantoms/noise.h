#pragma once
// Seeded contouring noise: what separates two observers drawing the same images.
#include <cstdint>
#include <random>
#include <vector>

#include "rvbench/contours.h"

namespace rvbench::phantoms {

struct ObserverNoiseParams {
  /// SD of a smooth radial (normal) displacement of each contour, mm: a sum of
  /// Fourier modes 1..radial_modes of equal variance, new per frame and slice.
  double radial_sd_mm = 0.0;
  int radial_modes = 4;
  /// SD of an observer's systematic outward (+) or inward (-) offset of every
  /// contour, mm: one value per subject (seed, subject), the same in every
  /// frame and slice. Observers differ mostly here (where they draw the
  /// border of trabeculated myocardium); zero-mean radial modes barely change
  /// a contour's area.
  double bias_sd_mm = 0.0;
  /// SD per in-plane axis of a per-slice shift (breath-hold misregistration),
  /// mm; the same for a slice in every frame.
  double shift_sd_mm = 0.0;
  /// Probability per frame that the observer leaves out the most basal
  /// contoured slice (basal-slice ambiguity).
  double basal_drop_probability = 0.0;

  bool any() const {
    return radial_sd_mm > 0 || bias_sd_mm > 0 || shift_sd_mm > 0 || basal_drop_probability > 0;
  }
};

/// A deterministic 64-bit seed from a root seed and integer keys (splitmix64).
std::uint64_t derive_seed(std::uint64_t root, std::initializer_list<std::uint64_t> keys);

/// Standard normal and uniform [0, 1) draws from the engine's raw output
/// (Box-Muller): identical on every platform, unlike std::normal_distribution
/// whose algorithm is implementation-defined.
double standard_normal(std::mt19937_64& rng);
double uniform01(std::mt19937_64& rng);

/// Applies the noise to one frame's slices in place. `subject` and `frame`
/// select the random streams, so results do not depend on call order or
/// threads. Throws InvalidInputError for negative SDs or a probability
/// outside [0, 1].
/// `first_slice_key` is added to each slice's index in the random streams:
/// a second call on other slices (long-axis ones) draws independent noise.
void apply_observer_noise(std::vector<Slice>& slices, const ObserverNoiseParams& params,
                          std::uint64_t seed, int subject, int frame,
                          std::uint64_t first_slice_key = 0);

}  // namespace rvbench::phantoms
