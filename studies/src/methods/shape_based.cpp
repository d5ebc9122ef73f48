// Shape-based interpolation (recon/baselines/shape_based.h) as a study method.
#include "recon/baselines/shape_based.h"

#include "registry.h"

namespace rvbench::studies {
namespace {

class ShapeBasedMethod : public MethodBackend {
 public:
  explicit ShapeBasedMethod(recon::ShapeBasedParams params) : params_(std::move(params)) {}
  MethodOutput run(const MethodCase& c) const override {
    return peer_output(
        recon::shape_based_surface(c.contours.frame(c.frame), c.contours.source, params_));
  }

 private:
  recon::ShapeBasedParams params_;
};

}  // namespace

MethodRegistration shape_based_method() {
  return {"shape-based", {"params"}, [](const MethodEntry& e) {
            return std::make_shared<const ShapeBasedMethod>(
                read_peer_params<recon::ShapeBasedParams>(e));
          }};
}

}  // namespace rvbench::studies
