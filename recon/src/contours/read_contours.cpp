// The input dispatcher: biv-me folder, NIfTI label map or contour JSON.
#include "metrics/core/errors.h"
#include "recon/contours/contour_io.h"
#include "recon/contours/nifti_io.h"

namespace rvbench::recon {
namespace fs = std::filesystem;

ContourSet read_contours(const fs::path& path, const InputOptions& options) {
  if (fs::is_directory(path)) return read_bivme_folder(path);
  if (!fs::exists(path)) throw IoError("input '" + path.string() + "' does not exist");
  if (is_nifti_path(path)) {
    if (options.labels.empty())
      throw InvalidInputError("label map '" + path.string() +
                              "': which label is which structure? Give a label mapping "
                              "(--labels acdc, --labels mnms or --labels RV=1,LV=3)");
    return read_nifti_labels(path, parse_label_mapping(options.labels));
  }
  return read_contours_json(path);
}

}  // namespace rvbench::recon
