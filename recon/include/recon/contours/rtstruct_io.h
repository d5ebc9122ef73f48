#pragma once
// DICOM RT Structure Sets (RTSTRUCT, PS3.3 A.19) in and out, with DCMTK
// (Debian's libdcmtk-dev; its dcmdata layer reads and writes the tags).
//
// An RTSTRUCT holds each ROI's contours as patient-space points (LPS, mm)
// per image plane, each contour naming (ContourImageSequence) the image it
// was drawn on. The contour model wants slices with their image geometry:
// with the referenced image series at hand (`images`), every contour takes
// its image's geometry, slice (by position) and frame (by trigger time);
// without it, contours are grouped into slices by their planes, one frame,
// and each slice gets a geometry of its own (1 mm "pixels" on the plane).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "rvbench/contours.h"

namespace rvbench::recon {

/// Which ROI is each structure: (structure, ROI name) pairs.
struct RoiMapping {
  std::vector<std::pair<std::string, std::string>> structures;
};

/// "RV=RV endo,LV=LV endo" (a structure, '=', an ROI name; names are
/// matched case-insensitively, ignoring surrounding blanks). Throws
/// InvalidInputError for an empty text, an entry without '=' or a name, or
/// a structure given twice.
RoiMapping parse_roi_mapping(const std::string& text);

struct RtstructReadParams {
  RoiMapping rois;
  /// The folder of the referenced images (any file in it that DCMTK reads
  /// as a DICOM image with a SOP instance UID and image plane attributes);
  /// empty: none.
  std::filesystem::path images;
  /// Contour points farther than this from their (referenced or fitted)
  /// plane are an error; planes closer than this are one slice (mm).
  double plane_tolerance_mm = 0.5;
  /// Contours whose planes deviate from the first one's by more than this
  /// are an error (degrees; without images).
  double parallel_tolerance_deg = 2.0;
};

/// Reads the CLOSED_PLANAR contours of the mapped ROIs (other geometric
/// types are skipped and noted in metadata["reader_notes"]). Frames: with
/// images, the images at one slice position ranked by TriggerTime (else by
/// InstanceNumber) give frame 0, 1, ...; without, one frame 0. Throws
/// IoError for a missing or unreadable file, InvalidInputError naming the
/// file and the problem for: not a DICOM file, not an RT Structure Set, an
/// ROI of the mapping absent (the message lists the ROIs present), no
/// contours for a mapped ROI, contour data whose count is not 3 x
/// NumberOfContourPoints or not finite, fewer than 3 points, a contour off
/// its referenced image's plane or not planar, a reference to an image the
/// folder does not hold, planes that are not parallel.
ContourSet read_rtstruct(const std::filesystem::path& path, const RtstructReadParams& params);

struct RtstructWriteParams {
  /// The image matrix of the written images (their pixel data is blank:
  /// the series carries the geometry the contours reference).
  int rows = 192, columns = 192;
  /// Patient and study names of every file.
  std::string patient_id = "rvbench-phantom";
};

/// Writes `contours` as an RT Structure Set `path` (one ROI per structure,
/// named as the structure) and the series it references into `images`
/// (one MR image per slice and frame: IM_FFF_SSS.dcm with the slice's
/// geometry and the frame's trigger time). UIDs are derived from the
/// contents (the same set, the same files). Every file is written
/// atomically. Throws IoError when a file cannot be written,
/// InvalidInputError for a set that fails validate().
void write_rtstruct(const std::filesystem::path& path, const std::filesystem::path& images,
                    const ContourSet& contours, const RtstructWriteParams& params = {});

/// Whether `path` names a DICOM file by its extension (.dcm).
bool is_dicom_path(const std::filesystem::path& path);

}  // namespace rvbench::recon
