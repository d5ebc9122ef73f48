#pragma once
// A segmentation label map: a volume of integer labels (one per structure, 0
// background), as segmentation networks and the public benchmarks write them.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace rvbench {

/// A stack of label images, one or more frames. Voxel (i, j, k) of frame t
/// holds labels[i + nx (j + ny (k + nz t))]; i runs along an image row
/// (DICOM's column index), j down a column (DICOM's row index), k from slice
/// to slice.
struct LabelVolume {
  std::array<int, 3> size{0, 0, 0};  ///< nx, ny, nz.
  int frames = 1;
  /// Voxel index (i, j, k, 1) to DICOM patient space (LPS, mm).
  Eigen::Matrix4d voxel_to_patient = Eigen::Matrix4d::Identity();
  /// Time between frames (ms); 0 when unknown.
  double frame_interval_ms = 0;
  std::vector<std::int32_t> labels;

  std::size_t index(int i, int j, int k, int t) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(size[0]) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(size[1]) *
                    (static_cast<std::size_t>(k) +
                     static_cast<std::size_t>(size[2]) * static_cast<std::size_t>(t)));
  }
  std::int32_t at(int i, int j, int k, int t = 0) const { return labels[index(i, j, k, t)]; }
};

/// Checks a volume's invariants: positive size, labels of size nx ny nz
/// frames, a finite voxel-to-patient map whose in-plane columns are
/// orthogonal (|cos| <= 1e-3: the contour model's image planes have
/// orthogonal rows and columns) and whose 3 x 3 part is not singular.
/// Throws InvalidInputError naming `source`.
void validate(const LabelVolume& volume, const std::string& source);

}  // namespace rvbench
