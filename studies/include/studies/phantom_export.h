#pragma once
// A phantom series written as a user's data arrives: contours JSON, a NIfTI
// label map or a DICOM RT Structure Set with its images. `rvbench phantom
// --format` writes them; studies read them back through the same readers
// as real data ("input_format" of a variant).
#include <filesystem>
#include <string>

#include "phantoms/acquisition.h"
#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"

namespace rvbench::studies {

enum class PhantomFormat {
  Contours,  ///< contours.json (observer noise and all).
  Nifti,  ///< labels.nii.gz: every frame's truth shape over each slice's slab, label 1 (no noise).
  Rtstruct,  ///< rtstruct.dcm (ROI named as the structure) and the images/ it references.
};

/// "json" (or "contours"), "nifti" or "rtstruct"; InvalidInputError naming
/// `where` otherwise.
PhantomFormat phantom_format_from_string(const std::string& text, const std::string& where);

/// Writes `series` into `out` in `format` and returns the file a reader
/// takes (contours.json, labels.nii.gz or rtstruct.dcm). The truth is not
/// written (phantoms::write_truth does).
std::filesystem::path write_phantom_input(const phantoms::PhantomSeries& series,
                                          const phantoms::AcquisitionParams& acquisition,
                                          PhantomFormat format, const std::filesystem::path& out);

/// The options that read write_phantom_input's file back (label 1 or the
/// ROI as acquisition.structure, the images folder beside it).
recon::InputOptions phantom_input_options(PhantomFormat format,
                                          const phantoms::AcquisitionParams& acquisition,
                                          const std::filesystem::path& out);

}  // namespace rvbench::studies
