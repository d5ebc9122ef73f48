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

/// A peer's result (mesh, volume, contoured slices, warnings) as a method's output.
template <class PeerResult>
MethodOutput peer_output(PeerResult&& r) {
  MethodOutput out;
  out.volume_ml = r.volume_ml;
  out.contoured_slices = r.contoured_slices;
  out.warnings = std::move(r.warnings);
  out.mesh = std::move(r.mesh);
  return out;
}

}  // namespace rvbench::studies
