#pragma once
// The contour data model that phantoms produce and the reconstruction consumes.
//
// ContourSet -> frames -> slices (each with its DICOM image geometry) ->
// closed contours in pixel coordinates, tagged with a structure name.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace rvbench {

/// DICOM image-plane geometry of one slice (PS3.3 C.7.6.2.1.1).
struct SliceGeometry {
  /// ImagePositionPatient: centre of the first transmitted pixel (i = 0, j = 0), mm.
  Eigen::Vector3d image_position_patient{0, 0, 0};
  /// ImageOrientationPatient[0..2]: direction X of increasing column index i (along a row).
  Eigen::Vector3d row_direction{1, 0, 0};
  /// ImageOrientationPatient[3..5]: direction Y of increasing row index j (down a column).
  Eigen::Vector3d column_direction{0, 1, 0};
  /// PixelSpacing = [row spacing, column spacing] in mm: the spacing between
  /// rows (along Y) first, then between columns (along X).
  Eigen::Vector2d pixel_spacing{1, 1};
  /// SliceThickness, mm (0 when unknown).
  double slice_thickness_mm = 0;
  /// Position of the slice plane along the stack normal, mm (SliceLocation).
  double slice_location_mm = 0;

  /// Unit slice normal X x Y.
  Eigen::Vector3d normal() const { return row_direction.cross(column_direction).normalized(); }
};

/// One closed contour (the last point connects back to the first).
struct Contour {
  std::string structure;                   ///< "RV", "RA", "PA", or any other name.
  std::vector<Eigen::Vector2d> points_px;  ///< #N by 2: (i, j) = (column, row) pixel coordinates.
  /// false: an open polyline, its last point not joined to its first
  /// (long-axis contours drawn with the valve side left open). Short-axis
  /// contours are closed.
  bool closed = true;
};

/// A point marked on a slice: a valve annulus point (biv-me's
/// TRICUSPID_VALVE, PULMONARY_VALVE, MITRAL_VALVE, AORTA_VALVE) or the apex
/// (APEX_POINT).
struct Landmark {
  std::string name;
  Eigen::Vector2d point_px{0, 0};  ///< (i, j) = (column, row) pixel coordinates.
};

/// A slice's view: the short-axis stack, or a long-axis view kept apart from it.
enum class SliceView { ShortAxis, LongAxis };
/// "SAX" or "LAX", as the contour formats write them.
const char* to_string(SliceView view);
/// "SAX" or "LAX"; throws InvalidInputError for any other name.
SliceView slice_view_from_string(const std::string& name);

/// One image slice of one frame.
struct Slice {
  std::string id;  ///< Unique within a frame; the same id across frames names the same position.
  SliceView view = SliceView::ShortAxis;
  SliceGeometry geometry;
  std::vector<Contour> contours;
  std::vector<Landmark> landmarks;
};

/// One time frame of the cardiac cycle.
struct Frame {
  int index = 0;                  ///< Frame number (0 = first acquired frame, usually ED).
  std::optional<double> time_ms;  ///< Trigger time when known.
  std::vector<Slice> slices;
};

/// All frames of one subject.
struct ContourSet {
  std::string source;  ///< Where it came from (file or folder), used in messages.
  std::map<std::string, std::string> metadata;
  std::vector<Frame> frames;

  /// The frame with this index; throws InvalidInputError naming the source when absent.
  const Frame& frame(int index) const;
};

/// Plausibility bounds of validate(): beyond them a number is a unit or typing error.
inline constexpr double kMaxPatientCoordinateMm = 1e5;
inline constexpr double kMaxPixelSpacingMm = 100;
inline constexpr double kMaxPixelCoordinate = 1e6;

/// Checks every invariant of the model and throws InvalidInputError with a
/// message that names `source`, the frame, slice and contour and what is
/// wrong: orientation vectors not unit length (tolerance 1e-3) or not
/// orthogonal (|X.Y| > 1e-3), zero/negative/non-finite spacing or thickness,
/// contours with fewer than 3 points, non-finite coordinates, duplicate
/// slice ids within a frame, empty structure names, and numbers beyond the
/// plausibility bounds above.
void validate(const ContourSet& contours);

}  // namespace rvbench
