// libFuzzer target: the NIfTI label-map reader and the label tracing. VTK's
// reader reads files only: each input is written to a scratch file (.nii,
// or .nii.gz when it starts with gzip's magic) and read with the mapping
// RV=1. Any input must be read or raise InvalidInputError / IoError. The
// seeds hold the .nii corpus and its gzip-compressed copies (run_fuzz.sh).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "recon/contours/contour_io.h"
#include "recon/contours/nifti_io.h"
#include "rvbench/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const bool gz = size >= 2 && data[0] == 0x1f && data[1] == 0x8b;
  const fs::path file = fs::temp_directory_path() /
                        ("fuzz-nifti-" + std::to_string(::getpid()) + (gz ? ".nii.gz" : ".nii"));
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  static const rvbench::recon::LabelMapping mapping = rvbench::recon::parse_label_mapping("RV=1");
  try {
    // A map that is read is a valid contour set: its JSON reads back to the
    // same text.
    const auto set = rvbench::recon::read_nifti_labels(file, mapping);
    const std::string written = rvbench::recon::contours_to_json(set);
    const auto again = rvbench::recon::parse_contours_json(written, "round-trip.json");
    if (rvbench::recon::contours_to_json(again) != written) __builtin_trap();
  } catch (const rvbench::InvalidInputError&) {
  } catch (const rvbench::IoError&) {
  }
  std::error_code ec;
  fs::remove(file, ec);
  return 0;
}
