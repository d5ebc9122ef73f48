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
  VolumeRestoreParams volume_restore;
  /// Applied with points.breath_hold_correction.
  BreathHoldParams breath_hold;
  /// Structures counted by the disc-summation baseline.
  std::vector<std::string> disc_structures{"RV"};
};

/// Every parameter, as `--params` and a study method's "params" take them.
nlohmann::json to_json(const ReconParams& params);
/// Named parameter sets: "default" (ReconParams{}), "paper" (the paper's
/// method as published, whatever the defaults become: no volume
/// restoration) and "volume-restore" (the defaults with VolumeRestoreParams
/// on). Throws
/// InvalidInputError naming `where` for any other name.
ReconParams preset_params(const std::string& name, const std::string& where);
/// A preset's name ("paper"), or an object of sections, optionally on top of
/// a preset ({"preset": "paper", "cut": {...}}). Throws InvalidInputError
/// naming `where` and the key for an unknown key or preset, a mistyped value
/// or a value outside its range (each section's validate()).
ReconParams recon_params_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace rvbench::recon
