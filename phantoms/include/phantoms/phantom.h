#pragma once
// A phantom series: a shape moving over the cardiac cycle, acquired as a
// short-axis contour stack, with exact truth per frame.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "phantoms/acquisition.h"
#include "phantoms/cohort.h"
#include "phantoms/long_axis.h"
#include "phantoms/motion.h"
#include "phantoms/noise.h"
#include "phantoms/shapes.h"
#include "rvbench/contours.h"

namespace rvbench::phantoms {

struct PhantomSpec {
  std::string family = "crescent-rv";
  nlohmann::json shape_params = nlohmann::json::object();
  CardiacMotionParams motion;
  AcquisitionParams acquisition;
  ObserverNoiseParams noise;
  /// Long-axis views beside the short-axis stack (none by default).
  LongAxisParams long_axis;
  std::uint64_t seed = 1;
};

struct FrameTruth {
  int index = 0;
  double time_ms = 0;
  double volume_ml = 0;  ///< Exact.
  Eigen::Vector3d apex{0, 0, 0};
  Eigen::Affine3d map_from_ed = Eigen::Affine3d::Identity();
};

struct Truth {
  Subject subject;
  nlohmann::json ed_shape;  ///< Shape::to_json() of the ED shape.
  std::vector<FrameTruth> frames;
  int ed_frame = 0;
  int es_frame = 0;
  nlohmann::json parameters;  ///< Every parameter used, including the seed.

  /// The exact shape at frame f. Throws InvalidInputError for an unknown frame.
  std::unique_ptr<Shape> frame_shape(int frame) const;
  /// The same from `ed`, the shape of shape_from_json(ed_shape) built once:
  /// the frames' shapes then share what the ED shape caches (its crease
  /// samples, 0.1 s per crescent), computed on the ED solid whichever shape
  /// asks first, so the results do not depend on the order of the queries.
  std::unique_ptr<Shape> frame_shape(int frame, const Shape& ed) const;
};

struct PhantomSeries {
  ContourSet contours;
  Truth truth;
};

/// Generates the series for one subject. The shape of `spec.family` is
/// scaled about its apex to the subject's EDV (when edv_ml > 0; otherwise
/// kept, and ESV = 0.45 EDV), moved by the motion model, acquired on a stack
/// planned at ED, and noised. Same spec, subject and index: same bytes.
/// Throws InvalidInputError for bad parameters (zero frames, negative axes,
/// an acquisition that misses the shape...).
PhantomSeries generate_series(const PhantomSpec& spec, const Subject& subject,
                              int subject_index = 0);

nlohmann::json truth_to_json(const Truth& truth);
Truth truth_from_json(const nlohmann::json& j, const std::string& source);
void write_truth(const std::filesystem::path& path, const Truth& truth);
Truth read_truth(const std::filesystem::path& path);

nlohmann::json spec_to_json(const PhantomSpec& spec);
/// Reads a spec; unknown keys and mistyped values give InvalidInputError.
PhantomSpec spec_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace rvbench::phantoms
