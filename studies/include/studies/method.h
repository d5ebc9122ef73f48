#pragma once
// One interface for every study method: the graph cut, the baselines and
// peers, and external programs are backends that turn one frame's contours
// into a volume (and, for surface methods, a mesh); the runner measures
// every backend's output alike (volume error, surface distances, quality,
// validity). Backends are found by their "kind" in one registry; a built-in
// method is one file in studies/src/methods/ and one line in its registry.
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "metrics/validity.h"
#include "recon/diagnostics.h"
#include "recon/params.h"
#include "rvbench/contours.h"
#include "rvbench/triangle_mesh.h"

namespace rvbench::studies {

/// What a method returns for one frame, before it is measured.
struct MethodOutput {
  double volume_ml = 0;
  std::optional<int> contoured_slices;
  /// The graph cut's volume straight from the cut and after smoothing (mL,
  /// summed over its groups): where its volume error comes from.
  std::optional<double> volume_cut_ml, volume_smoothed_ml;
  std::optional<TriangleMesh> mesh;      ///< Surface methods; measured by the runner.
  std::optional<MeshValidity> validity;  ///< Of `mesh`, when the method checked it itself.
  std::optional<recon::StageTimings> stage_ms;
  std::optional<double> command_ms;  ///< An external command's wall time.
  std::vector<std::string> warnings;
};

/// A failed case with a reason beyond its message (an external command's:
/// see ExternalMethodError). Any other exception fails a case too.
class MethodError : public std::runtime_error {
 public:
  MethodError(std::string reason, const std::string& message, std::string stderr_tail,
              double command_ms)
      : std::runtime_error(message),
        reason(std::move(reason)),
        stderr_tail(std::move(stderr_tail)),
        command_ms(command_ms) {}
  std::string reason;
  std::string stderr_tail;  ///< The last 4000 bytes the command wrote to stderr.
  double command_ms = 0;
};

/// One frame to run a method on.
struct MethodCase {
  const ContourSet& contours;
  int frame = 0;
  std::filesystem::path work_dir;  ///< The case's own folder (external methods run there).
};

class MethodBackend {
 public:
  virtual ~MethodBackend() = default;
  /// Runs the method on one frame; throws on failure. Safe to call from
  /// several threads at once.
  virtual MethodOutput run(const MethodCase& c) const = 0;
};

/// A method's entry in a study file, as its backend's factory gets it.
struct MethodEntry {
  const nlohmann::json& json;  ///< The entry's object ("name", "kind", ...).
  std::string name;
  std::string where;  ///< Names the entry in messages: FILE.methods[INDEX] (NAME).
  std::filesystem::path study_dir;
};

struct MethodRegistration {
  std::string kind;  ///< The entry's "kind", e.g. "graph-cut".
  /// Keys the entry may hold besides "name" and "kind".
  std::vector<std::string> keys;
  /// Builds the backend from the entry. Throws InvalidInputError naming
  /// entry.where for a bad key or value.
  std::function<std::shared_ptr<const MethodBackend>(const MethodEntry& entry)> make;
};

/// Every built-in kind, in the order messages list them.
const std::vector<MethodRegistration>& method_registry();

/// A study method: its name in the results and its backend.
struct Method {
  std::string name;
  std::string kind;
  std::shared_ptr<const MethodBackend> backend;
};

/// The graph cut's parameters of a graph-cut method, else nullptr.
const recon::ReconParams* graph_cut_params(const Method& method);

}  // namespace rvbench::studies
