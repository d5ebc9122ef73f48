// The contour-stacking peer (recon/baselines/voxel_contours.h) as a study method.
#include "recon/baselines/voxel_contours.h"

#include "registry.h"

namespace rvbench::studies {

MethodRegistration voxel_contours_method() {
  return peer_registration<recon::VoxelContoursParams, &recon::voxel_contours_surface>(
      "voxel-contours");
}

}  // namespace rvbench::studies
