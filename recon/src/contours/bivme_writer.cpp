// biv-me guide-point folders, written: the inverse of bivme_reader.cpp.
#include <cstdio>
#include <map>
#include <sstream>

#include "recon/contours/contour_io.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"

namespace rvbench::recon {
namespace fs = std::filesystem;

namespace {

std::string g17(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string guide_point_type(const Slice& slice, const std::string& structure) {
  if (slice.view == SliceView::LongAxis) {
    if (structure == "RV") return "LAX_RV_ENDOCARDIAL";  // read back as RV
    return structure.rfind("LAX_", 0) == 0 ? structure : "LAX_" + structure;
  }
  if (structure == "RV") return "SAX_RV_FREEWALL";
  if (structure == "LV") return "SAX_LV_ENDOCARDIAL";
  if (structure == "LV_EPI") return "SAX_LV_EPICARDIAL";
  return "SAX_" + structure;
}

}  // namespace

void write_bivme_folder(const fs::path& folder, const ContourSet& contours) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError("cannot create '" + folder.string() + "': " + ec.message());
  // Slice positions numbered in order of first appearance.
  std::map<std::string, int> number;
  std::ostringstream info;
  for (const auto& f : contours.frames)
    for (const auto& s : f.slices) {
      if (number.count(s.id)) continue;
      const int n = static_cast<int>(number.size()) + 1;
      number[s.id] = n;
      const auto& g = s.geometry;
      info << "rvbench." << n << "\tsliceID:\t" << n << "\tImagePositionPatient";
      for (int i = 0; i < 3; ++i) info << "\t" << g17(g.image_position_patient[i]);
      info << "\tImageOrientationPatient";
      for (int i = 0; i < 3; ++i) info << "\t" << g17(g.row_direction[i]);
      for (int i = 0; i < 3; ++i) info << "\t" << g17(g.column_direction[i]);
      info << "\tPixelSpacing\t" << g17(g.pixel_spacing[0]) << "\t" << g17(g.pixel_spacing[1])
           << "\n";
    }
  write_file_atomically(folder / "SliceInfoFile.txt", info.str());
  for (const auto& f : contours.frames) {
    std::ostringstream gp;
    gp << "x\ty\tz\tcontour type\tsliceID\tweight\ttime frame\n";
    for (const auto& s : f.slices)
      for (const auto& c : s.contours) {
        const std::string type = guide_point_type(s, c.structure);
        for (const auto& ij : c.points_px) {
          const Eigen::Vector3d p = pixel_to_patient(s.geometry, ij);
          gp << g17(p.x()) << "\t" << g17(p.y()) << "\t" << g17(p.z()) << "\t" << type << "\t"
             << number.at(s.id) << "\t1.0\t" << f.index << "\n";
        }
      }
    for (const auto& s : f.slices)
      for (const auto& l : s.landmarks) {
        const Eigen::Vector3d p = pixel_to_patient(s.geometry, l.point_px);
        gp << g17(p.x()) << "\t" << g17(p.y()) << "\t" << g17(p.z()) << "\t" << l.name << "\t"
           << number.at(s.id) << "\t1.0\t" << f.index << "\n";
      }
    char name[32];
    std::snprintf(name, sizeof name, "GPFile_%03d.txt", f.index);
    write_file_atomically(folder / name, gp.str());
  }
}

}  // namespace rvbench::recon
