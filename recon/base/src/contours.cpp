#include "rvbench/contours.h"

#include <cmath>
#include <set>
#include <sstream>

#include "rvbench/errors.h"

namespace rvbench {

const Frame& ContourSet::frame(int index) const {
  for (const auto& f : frames)
    if (f.index == index) return f;
  throw InvalidInputError("'" + source + "': no frame " + std::to_string(index));
}

const char* to_string(SliceView view) { return view == SliceView::LongAxis ? "LAX" : "SAX"; }

SliceView slice_view_from_string(const std::string& name) {
  if (name == "SAX") return SliceView::ShortAxis;
  if (name == "LAX") return SliceView::LongAxis;
  throw InvalidInputError("view must be \"SAX\" or \"LAX\", got \"" + name + "\"");
}

namespace {
std::string where(const ContourSet& set, const Frame& f, const Slice* s) {
  std::ostringstream os;
  os << "'" << set.source << "': frame " << f.index;
  if (s) os << ", slice '" << s->id << "'";
  return os.str();
}
}  // namespace

void validate(const ContourSet& set) {
  if (set.frames.empty()) throw InvalidInputError("'" + set.source + "': no frames");
  std::set<int> frame_indices;
  for (const auto& f : set.frames) {
    if (!frame_indices.insert(f.index).second)
      throw InvalidInputError(where(set, f, nullptr) + ": frame index appears twice");
    std::set<std::string> ids;
    for (const auto& s : f.slices) {
      const std::string at = where(set, f, &s);
      if (s.id.empty())
        throw InvalidInputError(where(set, f, nullptr) + ": a slice has an empty id");
      if (!ids.insert(s.id).second)
        throw InvalidInputError(at + ": slice id appears twice in the frame");
      const auto& g = s.geometry;
      if (!g.image_position_patient.allFinite())
        throw InvalidInputError(at + ": ImagePositionPatient is not finite");
      // Plausibility bounds (a scanner's field of view is under 1 m; pixels
      // under 100 mm): beyond them the geometry is a unit or typing error,
      // and products of such numbers overflow later stages.
      if (g.image_position_patient.cwiseAbs().maxCoeff() > kMaxPatientCoordinateMm)
        throw InvalidInputError(
            at + ": ImagePositionPatient lies more than 100 m from the origin (unit error?)");
      if (!g.row_direction.allFinite() || !g.column_direction.allFinite())
        throw InvalidInputError(at + ": ImageOrientationPatient is not finite");
      if (std::abs(g.row_direction.norm() - 1.0) > 1e-3 ||
          std::abs(g.column_direction.norm() - 1.0) > 1e-3)
        throw InvalidInputError(at +
                                ": ImageOrientationPatient vectors are not unit length (|X| = " +
                                std::to_string(g.row_direction.norm()) +
                                ", |Y| = " + std::to_string(g.column_direction.norm()) + ")");
      const double dot = g.row_direction.dot(g.column_direction);
      if (std::abs(dot) > 1e-3)
        throw InvalidInputError(
            at + ": ImageOrientationPatient vectors are not orthogonal (X.Y = " +
            std::to_string(dot) + (std::abs(dot) > 0.999 ? ", parallel)" : ")"));
      for (int k = 0; k < 2; ++k)
        if (!std::isfinite(g.pixel_spacing[k]) || g.pixel_spacing[k] <= 0)
          throw InvalidInputError(at + ": PixelSpacing[" + std::to_string(k) +
                                  "] must be finite and > 0, got " +
                                  std::to_string(g.pixel_spacing[k]));
        else if (g.pixel_spacing[k] > kMaxPixelSpacingMm)
          throw InvalidInputError(at + ": PixelSpacing[" + std::to_string(k) +
                                  "] = " + std::to_string(g.pixel_spacing[k]) +
                                  " mm is implausible (at most 100 mm)");
      if (!std::isfinite(g.slice_thickness_mm) || g.slice_thickness_mm < 0)
        throw InvalidInputError(at + ": SliceThickness must be finite and >= 0");
      if (!std::isfinite(g.slice_location_mm))
        throw InvalidInputError(at + ": slice location is not finite");
      for (std::size_t c = 0; c < s.contours.size(); ++c) {
        const auto& contour = s.contours[c];
        const std::string cat =
            at + ", contour " + std::to_string(c) + " (" + contour.structure + ")";
        if (contour.structure.empty())
          throw InvalidInputError(at + ", contour " + std::to_string(c) + ": empty structure name");
        if (contour.closed && contour.points_px.size() < 3)
          throw InvalidInputError(cat + ": a closed contour needs at least 3 points, got " +
                                  std::to_string(contour.points_px.size()));
        if (!contour.closed && contour.points_px.size() < 2)
          throw InvalidInputError(cat + ": an open contour needs at least 2 points, got " +
                                  std::to_string(contour.points_px.size()));
        if (!contour.closed && s.view != SliceView::LongAxis)
          throw InvalidInputError(cat +
                                  ": an open contour on a short-axis slice (only long-axis "
                                  "contours may be open polylines)");
        for (std::size_t p = 0; p < contour.points_px.size(); ++p)
          if (!contour.points_px[p].allFinite())
            throw InvalidInputError(cat + ": point " + std::to_string(p) + " is not finite");
          else if (contour.points_px[p].cwiseAbs().maxCoeff() > kMaxPixelCoordinate)
            throw InvalidInputError(cat + ": point " + std::to_string(p) +
                                    " lies more than 1e6 pixels from the image origin");
      }
      for (std::size_t k = 0; k < s.landmarks.size(); ++k) {
        const auto& l = s.landmarks[k];
        const std::string lat = at + ", landmark " + std::to_string(k) + " (" + l.name + ")";
        if (l.name.empty())
          throw InvalidInputError(at + ", landmark " + std::to_string(k) + ": empty name");
        if (!l.point_px.allFinite()) throw InvalidInputError(lat + ": the point is not finite");
        if (l.point_px.cwiseAbs().maxCoeff() > kMaxPixelCoordinate)
          throw InvalidInputError(lat +
                                  ": the point lies more than 1e6 pixels from the image origin");
      }
    }
  }
}

}  // namespace rvbench
