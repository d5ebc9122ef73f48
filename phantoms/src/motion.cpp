#include "phantoms/motion.h"

#include <cmath>
#include <numbers>

#include "rvbench/errors.h"

namespace rvbench::phantoms {

double filling_fraction(const CardiacMotionParams& p, int frame) {
  // A cine series has 20-50 frames; 1000 bounds memory and time for a typo.
  if (p.frames < 1 || p.frames > 1000)
    throw InvalidInputError("motion: frames must be between 1 and 1000, got " +
                            std::to_string(p.frames));
  if (!(p.es_fraction > 0 && p.es_fraction < 1))
    throw InvalidInputError("motion: es_fraction must lie in (0, 1)");
  if (frame < 0 || frame >= p.frames)
    throw InvalidInputError("motion: frame " + std::to_string(frame) + " out of range");
  const double phase = static_cast<double>(frame) / p.frames;
  constexpr double pi = std::numbers::pi;
  if (phase <= p.es_fraction) return 0.5 * (1 + std::cos(pi * phase / p.es_fraction));
  return 0.5 * (1 - std::cos(pi * (phase - p.es_fraction) / (1 - p.es_fraction)));
}

double frame_volume_ml(const CardiacMotionParams& p, int frame, double edv_ml, double esv_ml) {
  return esv_ml + (edv_ml - esv_ml) * filling_fraction(p, frame);
}

Eigen::Affine3d motion_map(const Eigen::Vector3d& apex, const Eigen::Vector3d& long_axis,
                           double ratio, double share) {
  if (!(ratio > 0)) throw InvalidInputError("motion: volume ratio must be > 0");
  const Eigen::Vector3d a = long_axis.normalized();
  const double s_l = std::pow(ratio, share);
  const double s_r = std::sqrt(ratio / s_l);
  const Eigen::Matrix3d L = s_r * Eigen::Matrix3d::Identity() + (s_l - s_r) * a * a.transpose();
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  m.linear() = L;
  m.translation() = apex - L * apex;
  return m;
}

}  // namespace rvbench::phantoms
