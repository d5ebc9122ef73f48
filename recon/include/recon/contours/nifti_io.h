#pragma once
// NIfTI-1 label maps (.nii, .nii.gz) in and out, with VTK's NIfTI reader and
// writer (vtkNIFTIImageReader / vtkNIFTIImageWriter: VTK is already a
// dependency, reads and writes both the plain and the gzipped form, and
// exposes the raw header, from which the geometry is computed here by the
// standard's rules rather than by VTK's re-ordered matrices).
//
// Geometry (NIfTI-1, nifti1.h "3D IMAGE (VOLUME) ORIENTATION AND LOCATION
// IN SPACE"): the sform (srow_x, srow_y, srow_z) when sform_code > 0, else
// the qform (quaternion b, c, d, qoffset, pixdim[1..3], qfac = pixdim[0])
// when qform_code > 0; a file with neither is rejected (its orientation is
// unknown). NIfTI's world space is RAS (+x right, +y anterior, +z superior),
// DICOM's patient space LPS: x and y change sign. Spatial units from
// xyzt_units (metre, mm, micron; unknown read as mm), the frame interval
// from pixdim[4] in its time unit.
#include <filesystem>

#include "recon/contours/label_map.h"

namespace rvbench::recon {

/// Reads a 3D (one frame) or 4D (frames along the 4th dimension) label map.
/// Labels must be integers: a float volume is accepted when every value is
/// integral (after scl_slope / scl_inter when the slope is not 0). Throws
/// IoError for a missing or unreadable file; InvalidInputError naming the
/// file and the problem for: not a NIfTI file, a truncated file, a
/// dimension other than 2, 3 or 4 (or a 5th, vector dimension), a complex or
/// RGB datatype, a NaN, infinite or non-integral label (naming the voxel
/// i, j, k and frame), no sform and no qform, a singular or shearing
/// transform (validate(LabelVolume)).
LabelVolume read_nifti_label_volume(const std::filesystem::path& path);

/// read_nifti_label_volume, then trace_label_volume.
ContourSet read_nifti_labels(const std::filesystem::path& path, const LabelMapping& mapping);

/// Writes the volume as NIfTI-1 (gzipped when the name ends in .gz), labels
/// as 16-bit integers (values outside int16 are an InvalidInputError), the
/// sform and the qform holding the same transform (a left-handed one with
/// qfac = -1), units mm and ms. Atomic: a failed write
/// leaves no file. Throws IoError when the file cannot be written.
void write_nifti_label_volume(const std::filesystem::path& path, const LabelVolume& volume);

/// Whether `path` names a NIfTI file by its extension (.nii or .nii.gz).
bool is_nifti_path(const std::filesystem::path& path);

}  // namespace rvbench::recon
