// libFuzzer target: the RT structure set reader (DCMTK). DCMTK's loadFile
// reads files: each input is written to a scratch .dcm file and read with
// the ROI mapping RV=RV twice, without images (slices from the planes) and
// with the image series of the malformed corpus (tests/malformed/
// rtstruct-images/images, whose SOP instances the seeds reference). Any
// input must be read or raise InvalidInputError / IoError; a set that is
// read is a valid contour set, and its JSON reads back to the same text.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "recon/contours/contour_io.h"
#include "recon/contours/rtstruct_io.h"
#include "rvbench/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const fs::path file =
      fs::temp_directory_path() / ("fuzz-rtstruct-" + std::to_string(::getpid()) + ".dcm");
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  static const rvbench::recon::RtstructReadParams params = [] {
    rvbench::recon::RtstructReadParams p;
    p.rois = rvbench::recon::parse_roi_mapping("RV=RV");
    return p;
  }();
  static const rvbench::recon::RtstructReadParams with_images = [] {
    rvbench::recon::RtstructReadParams p = params;
    p.images = fs::path(RVBENCH_SOURCE_DIR) / "tests/malformed/rtstruct-images/images";
    return p;
  }();
  for (const auto* p : {&params, &with_images}) {
    try {
      const auto set = rvbench::recon::read_rtstruct(file, *p);
      const std::string written = rvbench::recon::contours_to_json(set);
      const auto again = rvbench::recon::parse_contours_json(written, "round-trip.json");
      if (rvbench::recon::contours_to_json(again) != written) __builtin_trap();
    } catch (const rvbench::InvalidInputError&) {
    } catch (const rvbench::IoError&) {
    }
  }
  std::error_code ec;
  fs::remove(file, ec);
  return 0;
}
