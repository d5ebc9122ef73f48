#pragma once
// Cardiac motion: a physiological volume curve over one RR interval and the
// affine map that realises it on a shape.
#include <Eigen/Geometry>

namespace rvbench::phantoms {

struct CardiacMotionParams {
  int frames = 25;                   ///< Frames over one RR interval; ED at frame 0.
  double es_fraction = 0.38;         ///< End systole at this fraction of RR.
  double longitudinal_share = 0.35;  ///< Exponent share of the volume change from base descent.
};

/// Fraction of the stroke volume still in the ventricle at frame f:
/// 1 at ED (f = 0), 0 at ES (f / frames = es_fraction), raised-cosine
/// ejection and filling in between. Throws InvalidInputError for frames < 1
/// or es_fraction outside (0, 1).
double filling_fraction(const CardiacMotionParams& p, int frame);

/// Volume (mL) at frame f: esv + (edv - esv) * filling_fraction.
double frame_volume_ml(const CardiacMotionParams& p, int frame, double edv_ml, double esv_ml);

/// Affine map from the ED shape to the shape at volume ratio r = V/EDV:
/// scaling about the apex by s_l = r^share along the long axis and
/// s_r = sqrt(r / s_l) across it, so det = r exactly.
Eigen::Affine3d motion_map(const Eigen::Vector3d& apex, const Eigen::Vector3d& long_axis,
                           double volume_ratio, double longitudinal_share);

}  // namespace rvbench::phantoms
