// The input dispatcher: biv-me folder, NIfTI label map, RT structure set or
// contour JSON.
#include "recon/contours/contour_io.h"
#include "recon/contours/nifti_io.h"
#include "recon/contours/rtstruct_io.h"
#include "rvbench/errors.h"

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
  if (is_dicom_path(path)) {
    if (options.rois.empty())
      throw InvalidInputError("RT structure set '" + path.string() +
                              "': which ROI is which structure? Give an ROI mapping "
                              "(--roi RV=\"RV endo\")");
    RtstructReadParams p;
    p.rois = parse_roi_mapping(options.rois);
    p.images = options.images;
    return read_rtstruct(path, p);
  }
  return read_contours_json(path);
}

}  // namespace rvbench::recon
