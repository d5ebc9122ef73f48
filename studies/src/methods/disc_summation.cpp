// Disc summation (recon/baselines/disc_summation.h), the clinical standard,
// as a study method: a volume, no surface.
#include "recon/baselines/disc_summation.h"

#include "registry.h"
#include "rvbench/errors.h"

namespace rvbench::studies {
namespace {

class DiscSummationMethod : public MethodBackend {
 public:
  MethodOutput run(const MethodCase& c) const override {
    const auto ds = recon::disc_summation_volume(c.contours.frame(c.frame));
    MethodOutput out;
    out.volume_ml = ds.volume_ml;
    out.contoured_slices = ds.contoured_slices;
    return out;
  }
};

}  // namespace

MethodRegistration disc_summation_method() {
  return {"disc-summation", {"params"}, [](const MethodEntry& e) {
            if (e.json.contains("params"))
              throw InvalidInputError(e.where + ": method '" + e.name + "' takes no params");
            return std::make_shared<const DiscSummationMethod>();
          }};
}

}  // namespace rvbench::studies
