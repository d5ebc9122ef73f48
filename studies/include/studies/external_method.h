#pragma once
// The external-method plug-in: a study method that is another program. Per
// case the runner writes the frame's contours into the case's work folder,
// runs the command there and reads back what it wrote (a mesh, or a volume).
// The contract, with the exact files, is in studies/docs/external-methods.md.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "metrics/validity.h"
#include "rvbench/contours.h"
#include "rvbench/triangle_mesh.h"
#include "studies/method.h"

namespace rvbench::studies {

/// What the command receives: rvbench's contour JSON ({input} =
/// contours.json, one frame) or a biv-me folder ({input} = bivme/ with
/// SliceInfoFile.txt and one GPFile).
enum class ExternalInputFormat { RvbenchJson, Bivme };
NLOHMANN_JSON_SERIALIZE_ENUM(ExternalInputFormat,
                             {{ExternalInputFormat::RvbenchJson, "rvbench-json"},
                              {ExternalInputFormat::Bivme, "bivme"}})
/// What it returns: a closed surface (.vtp .stl .ply .obj .off) or a JSON
/// object with a finite positive "volume_ml".
enum class ExternalReturns { Mesh, Volume };
NLOHMANN_JSON_SERIALIZE_ENUM(ExternalReturns,
                             {{ExternalReturns::Mesh, "mesh"}, {ExternalReturns::Volume, "volume"}})

struct ExternalMethodSpec {
  /// argv, no shell. Placeholders, replaced inside every argument:
  /// {input} the contours written for the case, {output} the file the
  /// command must write, {case_dir} the case's work folder (also the working
  /// directory), {frame} the frame index, {study_dir} the study file's
  /// folder, {rvbench} this rvbench executable.
  std::vector<std::string> command;
  ExternalInputFormat input_format = ExternalInputFormat::RvbenchJson;
  ExternalReturns returns = ExternalReturns::Mesh;
  /// File name the command writes in the case folder; default mesh.vtp
  /// (Mesh) or volume.json (Volume).
  std::string output;
  double timeout_s = 60;
  /// Environment variables set on top of rvbench's own.
  std::map<std::string, std::string> env;
  /// Where {study_dir} points; a relative command argument without
  /// placeholders that names an existing file there is made absolute (the
  /// command runs in the case folder).
  std::filesystem::path study_dir = ".";
};

/// Throws InvalidInputError naming `where` for an empty command, an output name that is a path or
/// has an extension the kind cannot read, or a timeout not in (0, 86400] s.
void validate(const ExternalMethodSpec& spec, const std::string& where);

/// A failed external case: `reason` is one of start, exit, signal, timeout,
/// no-output, not-a-mesh, open-mesh, self-intersecting, bad-volume.
class ExternalMethodError : public MethodError {
 public:
  using MethodError::MethodError;
};

struct ExternalResult {
  std::optional<TriangleMesh> mesh;  ///< returns "mesh": closed and manifold, outward.
  MeshValidity validity;             ///< Of the mesh, as returned.
  double volume_ml = 0;              ///< The volume it returned, or its mesh's.
  double wall_ms = 0;                ///< The command's wall time.
  std::vector<std::string> warnings;
};

/// Runs one case: clears `case_dir`, writes frame `frame_index` of
/// `contours` there in the spec's input format, runs the command with the
/// placeholders replaced, and reads the output. A mesh that is closed and
/// manifold but oriented inward is turned outward (with a warning); its
/// other defects are left for the caller to measure. Throws
/// ExternalMethodError for every failure of the command or its output.
ExternalResult run_external_method(const ExternalMethodSpec& spec, const ContourSet& contours,
                                   int frame_index, const std::filesystem::path& case_dir);

}  // namespace rvbench::studies
