#pragma once
// Reading and writing contour sets.
//
// Formats:
//  - rvbench contour JSON, version 1 (recon/docs/contour-format.md);
//  - biv-me guide-point folders: GPFile_NNN.txt + SliceInfoFile.txt
//    (see read_bivme_folder).
#include <filesystem>
#include <string>
#include <vector>

#include "rvbench/contours.h"

namespace rvbench::recon {

inline constexpr int kContourFormatVersion = 1;

/// Reads an rvbench contour JSON file and validates it (see validate()).
/// Throws IoError when unreadable; InvalidInputError naming the file, frame,
/// slice and field for malformed JSON, missing or mistyped fields, an unknown
/// format name or schema version, and every invariant validate() checks.
ContourSet read_contours_json(const std::filesystem::path& path);

/// Parses JSON text; `source` names it in messages.
ContourSet parse_contours_json(const std::string& text, const std::string& source);

/// Serialises to the version-1 JSON text (deterministic: same set, same bytes).
std::string contours_to_json(const ContourSet& contours);

/// Writes the JSON file atomically.
void write_contours_json(const std::filesystem::path& path, const ContourSet& contours);

/// Settings of the biv-me reader.
struct BivmeReadParams {
  /// A jump larger than this between consecutive free-wall (or septal)
  /// points splits the polyline; the pieces are chained into one closed RV
  /// contour by nearest ends, starting with the longest (mm).
  double freewall_jump_mm = 5.0;
  /// Consecutive points closer than this are duplicates and dropped (mm).
  double duplicate_tolerance_mm = 1e-3;
  /// Two slices whose planes are within this distance (and parallel) are
  /// coplanar; the one with fewer contour points is dropped (mm).
  double coplanar_tolerance_mm = 0.5;
  /// Points farther than this from their slice plane are an error (mm).
  double plane_tolerance_mm = 0.5;
  /// Slices whose normal deviates from the short-axis stack's common normal by
  /// more than this are long-axis slices, held apart as view "LAX" (degrees).
  double stack_angle_tolerance_deg = 10.0;
};

/// Reads a biv-me guide-point folder. RV contours per short-axis slice are
/// SAX_RV_FREEWALL joined end to end with SAX_RV_SEPTUM (one closed contour,
/// structure "RV"); LV endocardium becomes "LV" and LV epicardium "LV_EPI";
/// long-axis contours are kept with view "LAX". Frames with missing slices are
/// accepted (those slices simply hold no contour in that frame). Decisions
/// taken (dropped coplanar slices, off-stack slices) are recorded in
/// metadata["reader_notes"]. Throws IoError / InvalidInputError naming the
/// file, line, frame and slice.
ContourSet read_bivme_folder(const std::filesystem::path& folder,
                             const BivmeReadParams& params = {});

/// Writes `contours` as a biv-me guide-point folder (created if needed):
/// SliceInfoFile.txt (one line per slice position, numbered 1, 2, ... in
/// the order the slices first appear) and GPFile_NNN.txt per frame (NNN =
/// the frame index). Short-axis "RV" contours are written whole as
/// SAX_RV_FREEWALL, "LV" as SAX_LV_ENDOCARDIAL, "LV_EPI" as
/// SAX_LV_EPICARDIAL; long-axis contours keep their structure name when it
/// starts with "LAX_" and become LAX_<structure> otherwise; other
/// short-axis structures become SAX_<structure>. Points are written in
/// patient coordinates with 17 significant digits, so read_bivme_folder
/// returns the same points. Files are written atomically; throws IoError.
void write_bivme_folder(const std::filesystem::path& folder, const ContourSet& contours);

/// One GPFile's text: its frame number and name (for messages).
struct BivmeFrameText {
  int index = 0;
  std::string name;
  std::string text;
};

/// read_bivme_folder on texts already in memory (the fuzz target's entry):
/// SliceInfoFile.txt's text and every GPFile's. `source` names the folder.
ContourSet parse_bivme(const std::string& slice_info_text, const std::string& slice_info_name,
                       std::vector<BivmeFrameText> gp_files, const std::string& source,
                       const BivmeReadParams& params = {});

/// How inputs that need more than their file are read.
struct InputOptions {
  /// Label mapping of NIfTI label maps (parse_label_mapping: "acdc",
  /// "mnms" or "RV=1,LV=3"). Required for them: the public conventions
  /// disagree on which label is the RV.
  std::string labels;
  /// ROI mapping of DICOM RT Structure Sets (parse_roi_mapping: "RV=RV
  /// endo"). Required for them.
  std::string rois;
  /// The folder of the images an RT Structure Set references (its slices'
  /// geometry and frames); empty: slices from the contours' planes.
  std::string images;
};

/// Reads any supported input: a .json file, a biv-me folder, a NIfTI label
/// map (.nii, .nii.gz; needs options.labels) or a DICOM RT Structure Set
/// (.dcm; needs options.rois, takes options.images). Throws IoError for a
/// missing input, InvalidInputError for a label map or structure set
/// without its mapping.
ContourSet read_contours(const std::filesystem::path& path, const InputOptions& options = {});

}  // namespace rvbench::recon
