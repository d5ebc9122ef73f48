#pragma once
// The phantom series the recon tests share: a family at the acquisition
// defaults (8 mm slices, 1.46 mm pixels, exact contours) for the subject of
// issue 3's acceptance tests, whose shapes keep their own size (no target
// volumes).
#include <cmath>

#include "phantoms/phantom.h"

namespace rvbench::test_support {

/// `spec` as given (family, frames, shape parameters), for that subject.
inline phantoms::PhantomSeries exact_series(const phantoms::PhantomSpec& spec) {
  return phantoms::generate_series(spec, phantoms::Subject{"s", 'F', 30, 1.6, 900, 0, 0});
}

/// `frames` frames of `family` with its default shape.
inline phantoms::PhantomSeries exact_series(const char* family, int frames = 1) {
  phantoms::PhantomSpec spec;
  spec.family = family;
  spec.motion.frames = frames;
  return exact_series(spec);
}

/// A case of the phantom-accuracy study: one subject of 150 / 60 mL, 10
/// frames, exact contours at the given slice spacing.
inline phantoms::PhantomSeries accuracy_case(const char* family, double slice_mm) {
  phantoms::PhantomSpec spec;
  spec.family = family;
  spec.motion.frames = 10;
  spec.acquisition.slice_thickness_mm = slice_mm;
  return phantoms::generate_series(spec, phantoms::Subject{"phantom", 'F', 30, 1.6, 900, 150, 60});
}

/// One subject's crescent on an oblique stack (tilted by tilt_deg against
/// its long axis) with non-square pixels (1.6 mm between rows, 1.3 mm
/// between columns): where a reader that swaps axes, spacings or patient
/// space conventions lands measurably elsewhere.
inline phantoms::PhantomSpec oblique_crescent(int frames, phantoms::ContourMode mode,
                                              double tilt_deg = 20, double slice_mm = 8) {
  phantoms::PhantomSpec spec;
  spec.family = "crescent-rv";
  spec.motion.frames = frames;
  spec.acquisition.mode = mode;
  spec.acquisition.stack_tilt_deg = tilt_deg;
  spec.acquisition.pixel_spacing_mm = {1.6, 1.3};
  spec.acquisition.slice_thickness_mm = slice_mm;
  return spec;
}

/// Mean over the mesh's vertices of their distance to the shape's surface (mm).
inline double mean_vertex_distance_mm(const TriangleMesh& mesh, const phantoms::Shape& shape) {
  double sum = 0;
  for (const auto& v : mesh.vertices)
    sum += std::abs(shape.closest_surface_point(v).signed_distance_mm);
  return sum / static_cast<double>(mesh.vertices.size());
}

/// Mean over the mesh's triangles, weighted by area, of their centroid's
/// distance to the shape's surface (mm): where a surface through points on
/// the truth deviates, between its vertices.
inline double mean_face_distance_mm(const TriangleMesh& mesh, const phantoms::Shape& shape) {
  double sum = 0, area = 0;
  for (const auto& t : mesh.triangles) {
    const auto& a = mesh.vertices[static_cast<std::size_t>(t[0])];
    const auto& b = mesh.vertices[static_cast<std::size_t>(t[1])];
    const auto& c = mesh.vertices[static_cast<std::size_t>(t[2])];
    const double w = 0.5 * (b - a).cross(c - a).norm();
    sum += w * std::abs(shape.closest_surface_point((a + b + c) / 3).signed_distance_mm);
    area += w;
  }
  return sum / area;
}

}  // namespace rvbench::test_support
