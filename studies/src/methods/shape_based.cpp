// Shape-based interpolation (recon/baselines/shape_based.h) as a study method.
#include "recon/baselines/shape_based.h"

#include "registry.h"

namespace rvbench::studies {

MethodRegistration shape_based_method() {
  return peer_registration<recon::ShapeBasedParams, &recon::shape_based_surface>("shape-based");
}

}  // namespace rvbench::studies
