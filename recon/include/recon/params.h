#pragma once
// Every parameter of the reconstruction, one struct per stage, with defaults
// (recon/docs/parameters.md lists them all). A run records the parameters
// it used (to_json); --params and a study method's "params" are read by
// recon_params_from_json, which validates every section as it reads it.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "recon/params/graph_cut_params.h"
#include "recon/params/point_set_params.h"
#include "recon/params/stack_params.h"
#include "recon/params/surface_params.h"

namespace rvbench::recon {

struct ReconParams {
  GroupingParams grouping;
  StackParams stack;
  PointSetParams points;
  GraphCutParams cut;
  HcSmoothingParams smoothing;
  RemeshParams remesh;
  LowAngleCleanupParams low_angle;
  /// Applied with points.breath_hold_correction.
  BreathHoldParams breath_hold;
  /// Structures counted by the disc-summation baseline.
  std::vector<std::string> disc_structures{"RV"};
};

/// Every parameter, as `--params` and a study method's "params" take them.
nlohmann::json to_json(const ReconParams& params);
/// Throws InvalidInputError naming `where` and the key for an unknown key, a
/// mistyped value or a value outside its range (each section's validate()).
ReconParams recon_params_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace rvbench::recon
