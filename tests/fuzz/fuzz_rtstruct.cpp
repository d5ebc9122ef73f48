// libFuzzer target: the RT structure set reader (DCMTK). DCMTK's loadFile
// reads files: each input is written to a scratch .dcm file and read with
// the ROI mapping RV=RV (no image folder). Any input must be read or raise
// InvalidInputError / IoError.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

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
  try {
    rvbench::recon::read_rtstruct(file, params);
  } catch (const rvbench::InvalidInputError&) {
  } catch (const rvbench::IoError&) {
  }
  std::error_code ec;
  fs::remove(file, ec);
  return 0;
}
