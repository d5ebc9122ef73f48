#include "rvbench/label_volume.h"

#include <Eigen/LU>
#include <cmath>

#include "rvbench/errors.h"

namespace rvbench {

using Eigen::Vector3d;

void validate(const LabelVolume& v, const std::string& source) {
  const std::string at = "label map '" + source + "'";
  if (v.size[0] < 1 || v.size[1] < 1 || v.size[2] < 1 || v.frames < 1)
    throw InvalidInputError(at + ": empty (size " + std::to_string(v.size[0]) + " x " +
                            std::to_string(v.size[1]) + " x " + std::to_string(v.size[2]) + ", " +
                            std::to_string(v.frames) + " frames)");
  const std::size_t n = static_cast<std::size_t>(v.size[0]) * static_cast<std::size_t>(v.size[1]) *
                        static_cast<std::size_t>(v.size[2]) * static_cast<std::size_t>(v.frames);
  if (v.labels.size() != n)
    throw InvalidInputError(at + ": holds " + std::to_string(v.labels.size()) +
                            " labels, its size needs " + std::to_string(n));
  if (!v.voxel_to_patient.allFinite())
    throw InvalidInputError(at + ": the voxel-to-patient transform is not finite");
  const Eigen::Matrix3d a = v.voxel_to_patient.topLeftCorner<3, 3>();
  const double scale = a.colwise().norm().maxCoeff();
  if (!(scale > 0) || std::abs(a.determinant()) <= 1e-9 * scale * scale * scale)
    throw InvalidInputError(at + ": the voxel-to-patient transform is singular");
  const Vector3d x = a.col(0), y = a.col(1);
  if (x.norm() <= 0 || y.norm() <= 0 || std::abs(x.normalized().dot(y.normalized())) > 1e-3)
    throw InvalidInputError(at +
                            ": the transform shears the image plane (its i and j axes are not "
                            "orthogonal), which DICOM image planes cannot hold");
}

}  // namespace rvbench
