// RT Structure Sets with DCMTK's dcmdata (see rtstruct_io.h).
#include "recon/contours/rtstruct_io.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcitem.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/oflog/oflog.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <numbers>
#include <set>

#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/polygon.h"
#include "text.h"

namespace rvbench::recon {
namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

bool is_dicom_path(const fs::path& path) {
  std::string e = path.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ".dcm";
}

namespace {

using text::trim;

std::string folded(const std::string& s) { return text::lower(trim(s)); }

// Backslash-separated decimal strings (DS) as numbers; false when one is
// not a finite number.
bool parse_decimals(const OFString& text, std::vector<double>& out) {
  out.clear();
  const char* p = text.c_str();
  const char* end = p + text.size();
  while (p < end) {
    const char* q = p;
    while (q < end && *q != '\\') ++q;
    const std::string item = trim(std::string(p, q));
    char* stop = nullptr;
    const double v = std::strtod(item.c_str(), &stop);
    if (item.empty() || stop != item.c_str() + item.size() || !std::isfinite(v)) return false;
    out.push_back(v);
    p = q + 1;
  }
  return true;
}

// The length of the valid UTF-8 sequence at s[i], or 0.
std::size_t utf8_sequence(const std::string& s, std::size_t i) {
  const auto b = static_cast<unsigned char>(s[i]);
  const std::size_t n = b < 0x80         ? 1
                        : (b >> 5) == 6  ? 2
                        : (b >> 4) == 14 ? 3
                        : (b >> 3) == 30 ? 4
                                         : 0;
  if (n == 0 || i + n > s.size() || (n == 2 && b < 0xC2) || b > 0xF4) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) >> 6) != 2) return 0;
  // No overlong forms, surrogates or code points beyond U+10FFFF.
  const auto c1 = n > 1 ? static_cast<unsigned char>(s[i + 1]) : 0;
  if ((b == 0xE0 && c1 < 0xA0) || (b == 0xED && c1 >= 0xA0) || (b == 0xF0 && c1 < 0x90) ||
      (b == 0xF4 && c1 >= 0x90))
    return 0;
  return n;
}

// DICOM strings as UTF-8: valid UTF-8 as it is, any other byte read as
// ISO 8859-1 (Latin-1, the most common Specific Character Set after
// ASCII), so that every name and warning can be written as JSON.
std::string to_utf8(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    if (const std::size_t n = utf8_sequence(s, i); n > 0) {
      out.append(s, i, n);
      i += n;
      continue;
    }
    const auto b = static_cast<unsigned char>(s[i++]);
    out += static_cast<char>(0xC0 | (b >> 6));
    out += static_cast<char>(0x80 | (b & 0x3F));
  }
  return out;
}

std::string get_string(DcmItem* item, const DcmTagKey& tag) {
  OFString s;
  if (item->findAndGetOFStringArray(tag, s).bad()) return "";
  return to_utf8(trim(s.c_str()));
}

bool get_decimals(DcmItem* item, const DcmTagKey& tag, std::vector<double>& out) {
  OFString s;
  if (item->findAndGetOFStringArray(tag, s).bad()) return false;
  return parse_decimals(s, out);
}

// One referenced image: its geometry and where it sits in the cine.
struct ImageInfo {
  SliceGeometry geometry;
  double trigger_ms = 0;
  long instance = 0;
  int slice = -1, frame = -1;
};

// The images of a folder by SOP instance UID, with slices (by position
// along the first image's normal) and frames (rank of trigger time, else
// instance number, at each position).
std::map<std::string, ImageInfo> read_images(const fs::path& dir, double tolerance_mm,
                                             int& slices) {
  if (!fs::is_directory(dir)) throw IoError("image folder '" + dir.string() + "' is not a folder");
  std::map<std::string, ImageInfo> images;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    DcmFileFormat ff;
    if (ff.loadFile(f.c_str()).bad()) continue;  // not DICOM: not an image of the series
    DcmDataset* ds = ff.getDataset();
    const std::string uid = get_string(ds, DCM_SOPInstanceUID);
    std::vector<double> ipp, iop, ps;
    if (uid.empty() || !get_decimals(ds, DCM_ImagePositionPatient, ipp) ||
        !get_decimals(ds, DCM_ImageOrientationPatient, iop) ||
        !get_decimals(ds, DCM_PixelSpacing, ps))
      continue;  // no image plane: not an image the contours can reference
    const std::string at = "image '" + f.string() + "'";
    if (ipp.size() != 3 || iop.size() != 6 || ps.size() != 2)
      throw InvalidInputError(at +
                              ": ImagePositionPatient, ImageOrientationPatient or "
                              "PixelSpacing has the wrong number of values");
    ImageInfo im;
    im.geometry.image_position_patient = {ipp[0], ipp[1], ipp[2]};
    im.geometry.row_direction = {iop[0], iop[1], iop[2]};
    im.geometry.column_direction = {iop[3], iop[4], iop[5]};
    im.geometry.pixel_spacing = {ps[0], ps[1]};
    std::vector<double> v;
    if (get_decimals(ds, DCM_SliceThickness, v) && v.size() == 1)
      im.geometry.slice_thickness_mm = v[0];
    if (get_decimals(ds, DCM_TriggerTime, v) && v.size() == 1) im.trigger_ms = v[0];
    Sint32 n = 0;
    if (ds->findAndGetSint32(DCM_InstanceNumber, n).good()) im.instance = n;
    const auto& g = im.geometry;
    if (std::abs(g.row_direction.norm() - 1) > 1e-3 ||
        std::abs(g.column_direction.norm() - 1) > 1e-3 ||
        std::abs(g.row_direction.dot(g.column_direction)) > 1e-3 || !(ps[0] > 0 && ps[1] > 0))
      throw InvalidInputError(at +
                              ": ImageOrientationPatient is not two orthogonal unit vectors "
                              "or PixelSpacing is not positive");
    if (!images.emplace(uid, im).second)
      throw InvalidInputError(at + ": SOP instance UID " + uid + " appears twice in '" +
                              dir.string() + "'");
  }
  if (images.empty())
    throw InvalidInputError("image folder '" + dir.string() + "' holds no DICOM image");
  const Vector3d normal = images.begin()->second.geometry.normal();
  // Slices: positions along the normal, merged within the tolerance.
  std::vector<double> positions;
  for (const auto& [uid, im] : images)
    positions.push_back(normal.dot(im.geometry.image_position_patient));
  std::sort(positions.begin(), positions.end());
  std::vector<double> levels;
  for (double p : positions)
    if (levels.empty() || p - levels.back() > tolerance_mm) levels.push_back(p);
  slices = static_cast<int>(levels.size());
  std::map<int, std::vector<std::pair<std::pair<double, long>, std::string>>> at_slice;
  for (auto& [uid, im] : images) {
    const double p = normal.dot(im.geometry.image_position_patient);
    const auto it = std::lower_bound(levels.begin(), levels.end(), p - tolerance_mm);
    im.slice = static_cast<int>(it - levels.begin());
    at_slice[im.slice].push_back({{im.trigger_ms, im.instance}, uid});
  }
  for (auto& [s, list] : at_slice) {
    std::sort(list.begin(), list.end());
    for (std::size_t r = 0; r < list.size(); ++r)
      images[list[r].second].frame = static_cast<int>(r);
  }
  return images;
}

// Newell's normal and the centroid of a closed polygon in 3D.
std::pair<Vector3d, Vector3d> plane_of(const std::vector<Vector3d>& p) {
  Vector3d n = Vector3d::Zero(), c = Vector3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vector3d& a = p[i];
    const Vector3d& b = p[(i + 1) % p.size()];
    n += Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                  (a.x() - b.x()) * (a.y() + b.y()));
    c += a;
  }
  return {n.norm() > 0 ? Vector3d(n.normalized()) : n, c / static_cast<double>(p.size())};
}

// DCMTK logs what it tolerates in a file (odd lengths, unknown tags) on
// stderr; what matters reaches the user as an exception instead.
void quiet_dcmtk() {
  static std::once_flag once;
  std::call_once(once, [] { OFLog::configure(OFLogger::OFF_LOG_LEVEL); });
}

}  // namespace

RoiMapping parse_roi_mapping(const std::string& mapping) {
  const std::string what = "ROI mapping '" + mapping + "'";
  RoiMapping m;
  std::set<std::string> names;
  for (const std::string& entry : text::split_trimmed(mapping, ',')) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos)
      throw InvalidInputError(what + ": '" + entry +
                              "' is not STRUCTURE=ROI NAME (e.g. RV=RV endo)");
    const std::string structure = trim(entry.substr(0, eq)), roi = trim(entry.substr(eq + 1));
    if (structure.empty() || roi.empty())
      throw InvalidInputError(what + ": '" + entry + "' names no structure or no ROI");
    if (!names.insert(structure).second)
      throw InvalidInputError(what + ": structure '" + structure + "' is given twice");
    m.structures.emplace_back(structure, roi);
  }
  return m;
}

namespace {

// The mapping's ROI numbers, each with its structure.
std::map<Sint32, std::string> mapped_rois(DcmDataset* ds, const RoiMapping& rois,
                                          const std::string& at) {
  std::map<std::string, Sint32> roi_number;  // folded name -> number
  std::vector<std::string> present;
  DcmItem* item = nullptr;
  for (long i = 0; ds->findAndGetSequenceItem(DCM_StructureSetROISequence, item, i).good(); ++i) {
    Sint32 number = 0;
    if (item->findAndGetSint32(DCM_ROINumber, number).bad()) continue;
    const std::string name = get_string(item, DCM_ROIName);
    present.push_back("'" + name + "'");
    roi_number.emplace(folded(name), number);
  }
  std::map<Sint32, std::string> structure_of;
  for (const auto& [structure, roi] : rois.structures) {
    const auto it = roi_number.find(folded(roi));
    if (it == roi_number.end()) {
      std::string list;
      for (const auto& p : present) list += (list.empty() ? "" : ", ") + p;
      throw InvalidInputError(at + ": no ROI named '" + roi + "' (for " + structure +
                              "); ROIs present: " + (list.empty() ? "none" : list));
    }
    structure_of[it->second] = structure;
  }
  return structure_of;
}

// One closed planar contour: its structure, points (patient space, mm) and
// referenced image UID.
struct Drawn {
  std::string structure, image;
  std::vector<Vector3d> points;
  std::string where;
};

// Contour k of an ROI's ContourSequence item `c`.
Drawn read_contour(DcmItem* c, const std::string& structure, const std::string& where) {
  std::vector<double> xyz;
  if (!get_decimals(c, DCM_ContourData, xyz))
    throw InvalidInputError(where +
                            ": ContourData is missing or holds a value that is not a "
                            "finite number");
  Sint32 declared = -1;
  c->findAndGetSint32(DCM_NumberOfContourPoints, declared);
  if (xyz.size() % 3 != 0 ||
      (declared >= 0 && static_cast<std::size_t>(declared) * 3 != xyz.size()))
    throw InvalidInputError(where + ": ContourData holds " + std::to_string(xyz.size()) +
                            " values for " + std::to_string(declared) + " points");
  if (xyz.size() < 9) throw InvalidInputError(where + ": fewer than 3 points");
  Drawn d;
  d.structure = structure;
  d.where = where;
  for (std::size_t q = 0; q + 2 < xyz.size(); q += 3)
    d.points.emplace_back(xyz[q], xyz[q + 1], xyz[q + 2]);
  DcmItem* ci = nullptr;
  if (c->findAndGetSequenceItem(DCM_ContourImageSequence, ci, 0).good())
    d.image = get_string(ci, DCM_ReferencedSOPInstanceUID);
  return d;
}

// The mapped ROIs' closed planar contours; other geometric types are
// counted in `skipped` by type. Throws when a mapped ROI has none.
std::vector<Drawn> drawn_contours(DcmDataset* ds, const std::map<Sint32, std::string>& structure_of,
                                  const RoiMapping& rois, const std::string& at,
                                  std::map<std::string, int>& skipped) {
  std::vector<Drawn> drawn;
  std::map<std::string, int> counts;
  DcmItem* item = nullptr;
  for (long r = 0; ds->findAndGetSequenceItem(DCM_ROIContourSequence, item, r).good(); ++r) {
    Sint32 ref = 0;
    if (item->findAndGetSint32(DCM_ReferencedROINumber, ref).bad()) continue;
    const auto s = structure_of.find(ref);
    if (s == structure_of.end()) continue;
    DcmItem* c = nullptr;
    for (long k = 0; item->findAndGetSequenceItem(DCM_ContourSequence, c, k).good(); ++k) {
      const std::string type = get_string(c, DCM_ContourGeometricType);
      if (type != "CLOSED_PLANAR") {
        ++skipped[type.empty() ? std::string("(no type)") : type];
        continue;
      }
      drawn.push_back(read_contour(c, s->second,
                                   at + ", ROI " + std::to_string(ref) + " (" + s->second +
                                       "), contour " + std::to_string(k)));
      ++counts[s->second];
    }
  }
  for (const auto& [structure, roi] : rois.structures)
    if (!counts.count(structure))
      throw InvalidInputError(at + ": ROI '" + roi + "' (" + structure +
                              ") has no closed planar contours");
  return drawn;
}

using SliceSlots = std::map<std::pair<int, int>, Slice>;  // (frame, slice)

std::string slice_id(int k) {
  char id[32];
  std::snprintf(id, sizeof id, "sax-%02d", k);
  return std::string(id);
}

// Slices and frames from the referenced images: each contour on its image's plane.
SliceSlots slices_from_images(const std::map<std::string, ImageInfo>& images,
                              const std::vector<Drawn>& drawn, const RtstructReadParams& params) {
  SliceSlots slots;
  for (const auto& [uid, im] : images) {
    Slice& s = slots[{im.frame, im.slice}];
    s.id = slice_id(im.slice);
    s.geometry = im.geometry;
  }
  for (const auto& d : drawn) {
    const auto it = images.find(d.image);
    if (it == images.end())
      throw InvalidInputError(d.where + ": references image '" + d.image + "', which the folder '" +
                              params.images.string() + "' does not hold");
    const SliceGeometry& g = it->second.geometry;
    Contour c;
    c.structure = d.structure;
    for (std::size_t q = 0; q < d.points.size(); ++q) {
      const double off = std::abs(distance_from_plane(g, d.points[q]));
      if (off > params.plane_tolerance_mm)
        throw InvalidInputError(d.where + ": point " + std::to_string(q) + " lies " +
                                std::to_string(off) + " mm off its referenced image's plane");
      c.points_px.push_back(patient_to_pixel(g, d.points[q]));
    }
    slots[{it->second.frame, it->second.slice}].contours.push_back(std::move(c));
  }
  return slots;
}

// Each contour's position along the first contour's normal n0, its plane
// checked to be parallel to n0's and its points to lie on it.
std::vector<double> contour_levels(const std::vector<Drawn>& drawn, const Vector3d& n0,
                                   const RtstructReadParams& params) {
  const double cos_tol = std::cos(params.parallel_tolerance_deg * std::numbers::pi / 180.0);
  std::vector<double> level(drawn.size());
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    const auto [n, c] = plane_of(drawn[k].points);
    if (n.norm() == 0) throw InvalidInputError(drawn[k].where + ": the contour encloses no area");
    for (std::size_t q = 0; q < drawn[k].points.size(); ++q) {
      const double off = std::abs(n.dot(drawn[k].points[q] - c));
      if (off > params.plane_tolerance_mm)
        throw InvalidInputError(drawn[k].where + ": point " + std::to_string(q) + " lies " +
                                std::to_string(off) + " mm off the contour's plane");
    }
    if (std::abs(n.dot(n0)) < cos_tol)
      throw InvalidInputError(drawn[k].where +
                              ": its plane is not parallel to the first contour's");
    level[k] = n0.dot(c);
  }
  return level;
}

// Without images every contour on one plane lands in one frame: two
// overlapping regions of one structure there are most likely two phases of
// a cine series, which only the images' frames tell apart.
void check_one_phase_per_plane(const SliceSlots& slots, const std::vector<Drawn>& drawn) {
  for (const auto& [key, s] : slots) {
    for (std::size_t a = 0; a < s.contours.size(); ++a)
      for (std::size_t b = a + 1; b < s.contours.size(); ++b)
        if (s.contours[a].structure == s.contours[b].structure &&
            regions_overlap(s.contours[a].points_px, s.contours[b].points_px))
          throw InvalidInputError(
              drawn.front().where.substr(0, drawn.front().where.find(", ROI ")) + ": plane " +
              s.id + " holds overlapping " + s.contours[a].structure +
              " contours: without --images every contour drawn on one plane lands in one frame, "
              "and these look like several phases of a cine series; give --images FOLDER (the "
              "images the structure set references) to split them into frames");
  }
}

// Without images: one frame, slices by the contours' positions along a
// common normal, each plane with its own frame (X the patient x axis
// projected onto it, or y).
SliceSlots slices_from_planes(const std::vector<Drawn>& drawn, const RtstructReadParams& params) {
  const auto [n0, c0] = plane_of(drawn.front().points);
  if (n0.norm() == 0)
    throw InvalidInputError(drawn.front().where + ": the contour encloses no area");
  const std::vector<double> level = contour_levels(drawn, n0, params);
  std::vector<double> sorted = level;
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> levels;
  for (double p : sorted)
    if (levels.empty() || p - levels.back() > params.plane_tolerance_mm) levels.push_back(p);
  Vector3d x = Vector3d::UnitX() - n0 * n0.x();
  if (x.norm() < 0.5) x = Vector3d::UnitY() - n0 * n0.y();
  x.normalize();
  const Vector3d y = n0.cross(x);
  SliceSlots slots;
  for (std::size_t k = 0; k < levels.size(); ++k) {
    Slice& s = slots[{0, static_cast<int>(k)}];
    s.id = slice_id(static_cast<int>(k));
    s.geometry.row_direction = x;
    s.geometry.column_direction = y;
    s.geometry.pixel_spacing = {1, 1};
    s.geometry.image_position_patient = n0 * levels[k];
    s.geometry.slice_location_mm = levels[k];
  }
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    const int slice = static_cast<int>(
        std::lower_bound(levels.begin(), levels.end(), level[k] - params.plane_tolerance_mm) -
        levels.begin());
    Slice& s = slots[{0, slice}];
    Contour c;
    c.structure = drawn[k].structure;
    for (const auto& p : drawn[k].points) c.points_px.push_back(patient_to_pixel(s.geometry, p));
    s.contours.push_back(std::move(c));
  }
  check_one_phase_per_plane(slots, drawn);
  return slots;
}

// The slots as frames (in order), each with its first image's trigger time.
void add_frames(SliceSlots& slots, const std::map<std::string, ImageInfo>& images,
                ContourSet& set) {
  std::map<int, double> trigger_ms;
  for (const auto& [uid, im] : images) trigger_ms.emplace(im.frame, im.trigger_ms);
  for (auto& [key, slice] : slots) {
    if (set.frames.empty() || set.frames.back().index != key.first) {
      Frame f;
      f.index = key.first;
      if (const auto t = trigger_ms.find(key.first); t != trigger_ms.end()) f.time_ms = t->second;
      set.frames.push_back(std::move(f));
    }
    set.frames.back().slices.push_back(std::move(slice));
  }
}

}  // namespace

ContourSet read_rtstruct(const fs::path& path, const RtstructReadParams& params) {
  const std::string at = "RT structure set '" + path.string() + "'";
  if (!fs::exists(path)) throw IoError(at + " does not exist");
  if (params.rois.structures.empty())
    throw InvalidInputError(at + ": the ROI mapping names no structure");
  quiet_dcmtk();
  DcmFileFormat ff;
  const OFCondition loaded = ff.loadFile(path.c_str());
  if (loaded.bad())
    throw InvalidInputError(at + ": not a readable DICOM file (" + loaded.text() + ")");
  DcmDataset* ds = ff.getDataset();
  const std::string sop_class = get_string(ds, DCM_SOPClassUID);
  if (sop_class != UID_RTStructureSetStorage)
    throw InvalidInputError(at + ": not an RT Structure Set (SOP class '" + sop_class +
                            "', modality '" + get_string(ds, DCM_Modality) + "')");
  const auto structure_of = mapped_rois(ds, params.rois, at);
  int slices = 0;
  std::map<std::string, ImageInfo> images;
  if (!params.images.empty())
    images = read_images(params.images, params.plane_tolerance_mm, slices);
  std::map<std::string, int> skipped;
  const std::vector<Drawn> drawn = drawn_contours(ds, structure_of, params.rois, at, skipped);

  ContourSet set;
  set.source = path.string();
  std::string notes;
  for (const auto& [type, n] : skipped)
    notes += (notes.empty() ? "" : "; ") + std::to_string(n) + " " + type + " contour(s) skipped";
  SliceSlots slots;
  if (!images.empty()) {
    slots = slices_from_images(images, drawn, params);
  } else {
    slots = slices_from_planes(drawn, params);
    notes += std::string(notes.empty() ? "" : "; ") +
             "no image folder: slices from the contours' planes, one frame";
  }
  add_frames(slots, images, set);
  if (!notes.empty()) set.metadata["reader_notes"] = notes;
  std::string mapping;
  for (const auto& [structure, roi] : params.rois.structures)
    mapping += (mapping.empty() ? "" : ",") + structure + "=" + roi;
  set.metadata["roi_mapping"] = mapping;
  validate(set);
  return set;
}

// ---- writing -------------------------------------------------------------------

namespace {

// A UID under 2.25 (a 128-bit number as a decimal integer, PS3.5 B.2)
// derived from `key` by two 64-bit FNV-1a hashes: the same contents give
// the same UIDs.
std::string derived_uid(const std::string& key) {
  auto fnv = [&](std::uint64_t h) {
    for (unsigned char c : key) h = (h ^ c) * 1099511628211ULL;
    return h;
  };
  // hi * 10^20 + lo with hi in [2^58, 2^59) and lo < 10^20: a decimal
  // integer without a leading zero, below 6e37 < 2^128.
  const std::uint64_t hi = (fnv(1469598103934665603ULL) >> 6) | (std::uint64_t{1} << 58),
                      lo = fnv(0x9e3779b97f4a7c15ULL);
  char low[32];
  std::snprintf(low, sizeof low, "%020llu", static_cast<unsigned long long>(lo));
  const std::string digits = std::to_string(hi) + low;
  return "2.25." + digits;
}

// A decimal string (DS) holds at most 16 characters: the most digits that fit.
std::string ds(double v) {
  char b[40];
  for (int digits = 15; digits > 6; --digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    if (std::strlen(b) <= 16) return b;
  }
  return b;
}

std::string ds_list(const std::vector<double>& v) {
  std::string s;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k) s += '\\';
    s += ds(v[k]);
  }
  return s;
}

void put(DcmItem* item, const DcmTagKey& tag, const std::string& value) {
  if (item->putAndInsertString(DcmTag(tag), value.c_str()).bad())
    throw AlgorithmError("DICOM writer: cannot set " + DcmTag(tag).toString() + " to '" + value +
                         "'");
}

DcmItem* append(DcmItem* parent, const DcmTagKey& seq) {
  DcmItem* item = nullptr;
  if (parent->findOrCreateSequenceItem(DcmTag(seq), item, -2).bad() || !item)
    throw AlgorithmError("DICOM writer: cannot add an item to " + DcmTag(seq).toString());
  return item;
}

void save(DcmFileFormat& ff, const fs::path& path) {
  write_atomically_with(path, [&](const fs::path& tmp) {
    const OFCondition c = ff.saveFile(tmp.c_str(), EXS_LittleEndianExplicit);
    if (c.bad()) throw IoError("cannot write '" + path.string() + "': " + c.text());
  });
}

void put_common(DcmItem* ds_, const RtstructWriteParams& p, const std::string& study,
                const std::string& frame_of_reference) {
  put(ds_, DCM_PatientName, p.patient_id);
  put(ds_, DCM_PatientID, p.patient_id);
  put(ds_, DCM_StudyInstanceUID, study);
  put(ds_, DCM_FrameOfReferenceUID, frame_of_reference);
  put(ds_, DCM_StudyID, "1");
}

// The UIDs of a written series, derived from its source and patient id.
struct SeriesUids {
  std::string base, study, images_series, frame_of_reference;
  explicit SeriesUids(const std::string& b)
      : base(b),
        study(derived_uid(b + "/study")),
        images_series(derived_uid(b + "/images")),
        frame_of_reference(derived_uid(b + "/frame-of-reference")) {}
};

// A blank MR image carrying slice `s` of frame `f`'s geometry.
void write_image(const Frame& f, const Slice& s, int k, const std::string& uid, const SeriesUids& u,
                 const RtstructWriteParams& p, const fs::path& file) {
  DcmFileFormat ff;
  DcmItem* d = ff.getDataset();
  put(d, DCM_SOPClassUID, UID_MRImageStorage);
  put(d, DCM_SOPInstanceUID, uid);
  put(d, DCM_Modality, "MR");
  put_common(d, p, u.study, u.frame_of_reference);
  put(d, DCM_SeriesInstanceUID, u.images_series);
  put(d, DCM_SeriesNumber, "1");
  put(d, DCM_InstanceNumber, std::to_string(f.index * 1000 + k + 1));
  const auto& g = s.geometry;
  put(d, DCM_ImagePositionPatient,
      ds_list({g.image_position_patient.x(), g.image_position_patient.y(),
               g.image_position_patient.z()}));
  put(d, DCM_ImageOrientationPatient,
      ds_list({g.row_direction.x(), g.row_direction.y(), g.row_direction.z(),
               g.column_direction.x(), g.column_direction.y(), g.column_direction.z()}));
  put(d, DCM_PixelSpacing, ds_list({g.pixel_spacing[0], g.pixel_spacing[1]}));
  if (g.slice_thickness_mm > 0) put(d, DCM_SliceThickness, ds(g.slice_thickness_mm));
  put(d, DCM_SliceLocation, ds(g.slice_location_mm));
  put(d, DCM_TriggerTime, ds(f.time_ms.value_or(static_cast<double>(f.index))));
  put(d, DCM_SamplesPerPixel, "1");
  put(d, DCM_PhotometricInterpretation, "MONOCHROME2");
  put(d, DCM_Rows, std::to_string(p.rows));
  put(d, DCM_Columns, std::to_string(p.columns));
  put(d, DCM_BitsAllocated, "16");
  put(d, DCM_BitsStored, "16");
  put(d, DCM_HighBit, "15");
  put(d, DCM_PixelRepresentation, "0");
  const std::vector<Uint16> blank(
      static_cast<std::size_t>(p.rows) * static_cast<std::size_t>(p.columns), 0);
  if (d->putAndInsertUint16Array(DCM_PixelData, blank.data(),
                                 static_cast<unsigned long>(blank.size()))
          .bad())
    throw AlgorithmError("DICOM writer: cannot set the pixel data");
  save(ff, file);
}

// ROI `r` (number r + 1) of the structure set: its contours on every
// frame's short-axis slices, each referencing its image.
void put_roi(DcmItem* d, std::size_t r, const std::string& structure, const ContourSet& set,
             const std::map<std::pair<int, std::string>, std::string>& image_uid,
             const SeriesUids& u) {
  const std::string number = std::to_string(r + 1);
  DcmItem* roi = append(d, DCM_StructureSetROISequence);
  put(roi, DCM_ROINumber, number);
  put(roi, DCM_ReferencedFrameOfReferenceUID, u.frame_of_reference);
  put(roi, DCM_ROIName, structure);
  put(roi, DCM_ROIGenerationAlgorithm, "AUTOMATIC");
  DcmItem* rc = append(d, DCM_ROIContourSequence);
  put(rc, DCM_ReferencedROINumber, number);
  put(rc, DCM_ROIDisplayColor, "255\\0\\0");
  for (const auto& f : set.frames)
    for (const auto& s : f.slices)
      for (const auto& c : s.contours) {
        if (c.structure != structure || s.view != SliceView::ShortAxis) continue;
        DcmItem* ct = append(rc, DCM_ContourSequence);
        DcmItem* ci = append(ct, DCM_ContourImageSequence);
        put(ci, DCM_ReferencedSOPClassUID, UID_MRImageStorage);
        put(ci, DCM_ReferencedSOPInstanceUID, image_uid.at({f.index, s.id}));
        put(ct, DCM_ContourGeometricType, "CLOSED_PLANAR");
        put(ct, DCM_NumberOfContourPoints, std::to_string(c.points_px.size()));
        std::vector<double> xyz;
        xyz.reserve(3 * c.points_px.size());
        for (const auto& q : c.points_px) {
          const Vector3d x = pixel_to_patient(s.geometry, q);
          xyz.insert(xyz.end(), {x.x(), x.y(), x.z()});
        }
        put(ct, DCM_ContourData, ds_list(xyz));
      }
  DcmItem* obs = append(d, DCM_RTROIObservationsSequence);
  put(obs, DCM_ObservationNumber, number);
  put(obs, DCM_ReferencedROINumber, number);
  put(obs, DCM_RTROIInterpretedType, "ORGAN");
  put(obs, DCM_ROIInterpreter, "");
}

}  // namespace

void write_rtstruct(const fs::path& path, const fs::path& image_dir, const ContourSet& set,
                    const RtstructWriteParams& p) {
  validate(set);
  quiet_dcmtk();
  const SeriesUids u(set.source + "/" + p.patient_id);
  std::map<std::pair<int, std::string>, std::string> image_uid;  // (frame, slice id)
  for (const auto& f : set.frames) {
    int k = 0;
    for (const auto& s : f.slices) {
      if (s.view != SliceView::ShortAxis) continue;
      const std::string uid =
          derived_uid(u.base + "/image/" + std::to_string(f.index) + "/" + s.id);
      image_uid[{f.index, s.id}] = uid;
      char name[64];
      std::snprintf(name, sizeof name, "IM_%03d_%03d.dcm", f.index, k);
      write_image(f, s, k, uid, u, p, image_dir / name);
      ++k;
    }
  }
  // The structure set.
  DcmFileFormat ff;
  DcmItem* d = ff.getDataset();
  put(d, DCM_SOPClassUID, UID_RTStructureSetStorage);
  put(d, DCM_SOPInstanceUID, derived_uid(u.base + "/rtstruct"));
  put(d, DCM_Modality, "RTSTRUCT");
  put_common(d, p, u.study, u.frame_of_reference);
  put(d, DCM_SeriesInstanceUID, derived_uid(u.base + "/rtstruct-series"));
  put(d, DCM_SeriesNumber, "2");
  put(d, DCM_StructureSetLabel, "rvbench");
  {
    DcmItem* rfor = append(d, DCM_ReferencedFrameOfReferenceSequence);
    put(rfor, DCM_FrameOfReferenceUID, u.frame_of_reference);
    DcmItem* rstudy = append(rfor, DCM_RTReferencedStudySequence);
    put(rstudy, DCM_ReferencedSOPClassUID, "1.2.840.10008.3.1.2.3.1");  // Detached Study Management
    put(rstudy, DCM_ReferencedSOPInstanceUID, u.study);
    DcmItem* rseries = append(rstudy, DCM_RTReferencedSeriesSequence);
    put(rseries, DCM_SeriesInstanceUID, u.images_series);
    for (const auto& [key, uid] : image_uid) {
      DcmItem* ci = append(rseries, DCM_ContourImageSequence);
      put(ci, DCM_ReferencedSOPClassUID, UID_MRImageStorage);
      put(ci, DCM_ReferencedSOPInstanceUID, uid);
    }
  }
  std::vector<std::string> structures;
  for (const auto& f : set.frames)
    for (const auto& s : f.slices)
      for (const auto& c : s.contours)
        if (std::find(structures.begin(), structures.end(), c.structure) == structures.end())
          structures.push_back(c.structure);
  for (std::size_t r = 0; r < structures.size(); ++r)
    put_roi(d, r, structures[r], set, image_uid, u);
  save(ff, path);
}

}  // namespace rvbench::recon
