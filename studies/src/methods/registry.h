#pragma once
// What the built-in methods' files share (studies/src/methods/).
#include <string>

#include "rvbench/errors.h"
#include "rvbench/json_fields.h"
#include "studies/method.h"

namespace rvbench::studies {

// One line per built-in method: X(name) for name_method() in name.cpp.
#define RVBENCH_BUILTIN_METHODS(X) \
  X(graph_cut)                     \
  X(disc_summation)                \
  X(voxel_contours)                \
  X(shape_based)                   \
  X(voxel_count)                   \
  X(external)

#define RVBENCH_DECLARE_METHOD(name) MethodRegistration name##_method();
RVBENCH_BUILTIN_METHODS(RVBENCH_DECLARE_METHOD)
#undef RVBENCH_DECLARE_METHOD

/// A peer method's "params", read strictly and validated (recon::validate);
/// errors name the entry.
template <class Params>
Params read_peer_params(const MethodEntry& e) {
  Params p;
  if (!e.json.contains("params")) return p;
  const std::string where = e.where + "." + e.name + ".params";
  read_strict(e.json["params"], p, where);
  try {
    validate(p);
  } catch (const InvalidInputError& ex) {
    throw InvalidInputError(where + ": " + ex.what());
  }
  return p;
}

/// A peer method (recon/baselines/): `surface(frame, source, params)`
/// returns a mesh, a volume, the contoured slices and warnings; its
/// parameters are the entry's "params", read by read_peer_params.
template <class Params, auto Surface>
class PeerMethod : public MethodBackend {
 public:
  explicit PeerMethod(Params params) : params_(std::move(params)) {}
  MethodOutput run(const MethodCase& c) const override {
    auto r = Surface(c.contours.frame(c.frame), c.contours.source, params_);
    MethodOutput out;
    out.volume_ml = r.volume_ml;
    out.contoured_slices = r.contoured_slices;
    out.warnings = std::move(r.warnings);
    out.mesh = std::move(r.mesh);
    return out;
  }

 private:
  Params params_;
};

template <class Params, auto Surface>
MethodRegistration peer_registration(const char* kind) {
  return {kind, {"params"}, [](const MethodEntry& e) {
            return std::make_shared<const PeerMethod<Params, Surface>>(read_peer_params<Params>(e));
          }};
}

}  // namespace rvbench::studies
