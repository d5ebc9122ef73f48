// The contour-stacking peer (recon/baselines/voxel_contours.h) as a study method.
#include "recon/baselines/voxel_contours.h"

#include "registry.h"

namespace rvbench::studies {
namespace {

class VoxelContoursMethod : public MethodBackend {
 public:
  explicit VoxelContoursMethod(recon::VoxelContoursParams params) : params_(std::move(params)) {}
  MethodOutput run(const MethodCase& c) const override {
    return peer_output(
        recon::voxel_contours_surface(c.contours.frame(c.frame), c.contours.source, params_));
  }

 private:
  recon::VoxelContoursParams params_;
};

}  // namespace

MethodRegistration voxel_contours_method() {
  return {"voxel-contours", {"params"}, [](const MethodEntry& e) {
            return std::make_shared<const VoxelContoursMethod>(
                read_peer_params<recon::VoxelContoursParams>(e));
          }};
}

}  // namespace rvbench::studies
