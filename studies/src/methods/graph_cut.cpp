// The paper's method (recon/reconstruct.h) as a study method.
#include "recon/reconstruct.h"
#include "registry.h"

namespace rvbench::studies {
namespace {

class GraphCutMethod : public MethodBackend {
 public:
  explicit GraphCutMethod(recon::ReconParams params) : params_(std::move(params)) {}
  const recon::ReconParams& params() const { return params_; }

  MethodOutput run(const MethodCase& c) const override {
    recon::FrameReconstruction r = recon::reconstruct_frame(c.contours, c.frame, params_);
    MethodOutput out;
    out.volume_ml = r.volume_ml;
    out.contoured_slices = r.contoured_slices;
    double cut = 0, smoothed = 0;
    for (const auto& g : r.groups) {
      cut += g.volume_cut_ml;
      smoothed += g.volume_smoothed_ml;
    }
    out.volume_cut_ml = cut;
    out.volume_smoothed_ml = smoothed;
    out.stage_ms = r.timings;
    out.warnings = std::move(r.warnings);  // input repairs and contours left out
    out.validity = r.validity;             // reconstruct_frame checked it
    out.mesh = std::move(r.mesh);
    return out;
  }

 private:
  recon::ReconParams params_;
};

}  // namespace

MethodRegistration graph_cut_method() {
  return {"graph-cut", {"params"}, [](const MethodEntry& e) {
            recon::ReconParams params;
            if (e.json.contains("params"))
              params = recon::recon_params_from_json(e.json["params"],
                                                     e.where + "." + e.name + ".params");
            return std::make_shared<const GraphCutMethod>(std::move(params));
          }};
}

const recon::ReconParams* graph_cut_params(const Method& method) {
  const auto* gc = dynamic_cast<const GraphCutMethod*>(method.backend.get());
  return gc ? &gc->params() : nullptr;
}

}  // namespace rvbench::studies
