// The whole method for one frame (recon/reconstruct.h) against analytic truth, on real data, and on
// bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <thread>
#include <unordered_map>

#include "cut/delaunay.h"
#include "cut/graph_cut.h"
#include "dense_contours.h"
#include "frame_stages.h"
#include "mesh_checks.h"
#include "metrics/validity.h"
#include "phantom_series.h"
#include "phantoms/acquisition.h"
#include "phantoms/phantom.h"
#include "points/cut_planes.h"
#include "points/medial_axis.h"
#include "recon/baselines/disc_summation.h"
#include "recon/contours/contour_io.h"
#include "recon/contours/nifti_io.h"
#include "recon/contours/rtstruct_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"
#include "stack/stack.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(Reconstruction, PhantomVolumesSurfacesAndValidity) {
  // 8 mm slices, 1.46 mm pixels, exact contours. Measured volume errors
  // -0.04 % (ellipsoid), -0.36 % (truncated ellipsoid), -0.27 % (crescent);
  // mean vertex distances to the true surface 0.143, 0.051, 0.066 mm; worst
  // vertex 3.2, 1.1, 3.6 mm (at the apex, extrapolated beyond the last
  // contour). Bounds: |error| within the measured value plus 0.25 points,
  // mean distance within the measured value plus 0.05 mm, worst vertex
  // within half the slice spacing (4 mm); every mesh a closed sphere.
  struct Case {
    const char* family;
    double max_error_percent, max_mean_mm;
  };
  for (const Case c : {Case{"ellipsoid", 0.3, 0.19}, Case{"truncated-ellipsoid", 0.6, 0.1},
                       Case{"crescent-rv", 0.5, 0.12}}) {
    const auto series = test_support::exact_series(c.family);
    const auto shape = series.truth.frame_shape(0);
    const auto r = reconstruct_frame(series.contours, 0);
    EXPECT_TRUE(test_support::is_closed_sphere(r.mesh)) << c.family;
    const double truth = series.truth.frames[0].volume_ml;
    EXPECT_LT(std::abs(100 * (r.volume_ml - truth) / truth), c.max_error_percent)
        << c.family << " " << r.volume_ml;
    double worst = 0, sum = 0;
    for (const auto& v : r.mesh.vertices) {
      const double d = std::abs(shape->closest_surface_point(v).signed_distance_mm);
      worst = std::max(worst, d);
      sum += d;
    }
    EXPECT_LT(worst, 4.0) << c.family;
    EXPECT_LT(sum / static_cast<double>(r.mesh.vertices.size()), c.max_mean_mm) << c.family;
    EXPECT_GT(r.disc_volume_ml, 0);
  }
}

namespace {
ContourSet square_stack(int slices, double tilt = 0) {
  ContourSet set;
  set.source = "test";
  Frame f;
  for (int k = 0; k < slices; ++k) {
    Slice s;
    s.id = std::string(1, 's').append(
        std::to_string(k));  // not "s" + ...: g++ 12's -Wrestrict false positive
    s.geometry.image_position_patient = {0, 0, 8.0 * k};
    if (k == 1 && tilt != 0) {
      s.geometry.column_direction = Vector3d(0, std::cos(tilt), std::sin(tilt));
    }
    s.contours.push_back({"RV", {{10, 10}, {40, 10}, {40, 40}, {10, 40}}});
    f.slices.push_back(s);
  }
  set.frames.push_back(f);
  return set;
}
}  // namespace

TEST(Pipeline, AContourLeftOutOfTheSurfaceIsNamed) {
  // Four 30 px squares and, on a fifth slice, a small square far to the
  // side (no overlap, beyond proximity matching): a branch end of its own.
  // The surface keeps one component, so that contour's part is dropped, and
  // the frame must say so, naming the slice.
  auto set = square_stack(4);
  Slice far;
  far.id = "far";
  far.geometry.image_position_patient = {0, 0, 32.0};
  far.contours.push_back({"RV", {{110, 110}, {120, 110}, {120, 120}, {110, 120}}});
  set.frames[0].slices.push_back(far);
  const auto r = reconstruct_frame(set, 0);
  ASSERT_TRUE(test_support::is_closed_sphere(r.mesh));
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_GT(r.groups[0].cut.repair.dropped_inside_ml, 0.0);
  int named = 0;
  for (const auto& w : r.warnings)
    named += w.find("slice 'far'") != std::string::npos &&
             w.find("is not connected") != std::string::npos;
  EXPECT_EQ(named, 1) << r.groups[0].cut.repair.dropped_inside_ml << " mL; "
                      << (r.warnings.empty() ? "" : r.warnings[0]);
  // The four squares alone drop nothing and warn of nothing.
  const auto clean = reconstruct_frame(square_stack(4), 0);
  EXPECT_EQ(clean.groups.at(0).cut.repair.dropped_inside_ml, 0.0);
  for (const auto& w : clean.warnings)
    EXPECT_EQ(w.find("is not connected"), std::string::npos) << w;
}

TEST(BadInput, ClearErrors) {
  auto one = square_stack(1);
  EXPECT_THROW(reconstruct_frame(one, 0), InvalidInputError);
  auto tilted = square_stack(3, 0.3);
  try {
    reconstruct_frame(tilted, 0);
    ADD_FAILURE() << "non-parallel slices accepted";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("not parallel"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("slice 's1'"), std::string::npos) << e.what();
  }
  auto bowtie = square_stack(3);
  bowtie.frames[0].slices[1].contours[0].points_px = {{10, 10}, {40, 40}, {40, 10}, {10, 40}};
  ReconParams strict;
  strict.stack.repair_self_intersections = false;
  try {
    reconstruct_frame(bowtie, 0, strict);
    ADD_FAILURE() << "self-intersecting contour accepted";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("intersects itself"), std::string::npos) << e.what();
  }
  auto overlapping = square_stack(3);
  overlapping.frames[0].slices[1].contours.push_back(
      {"RV", {{20, 20}, {50, 20}, {50, 50}, {20, 50}}});
  EXPECT_THROW(reconstruct_frame(overlapping, 0), InvalidInputError);
  auto collinear = square_stack(3);
  collinear.frames[0].slices[1].contours[0].points_px = {{10, 10}, {20, 20}, {30, 30}};
  EXPECT_THROW(reconstruct_frame(collinear, 0), InvalidInputError);
  auto empty = square_stack(3);
  for (auto& s : empty.frames[0].slices) s.contours[0].structure = "LV";
  EXPECT_THROW(reconstruct_frame(empty, 0), InvalidInputError);
}

TEST(BadInput, FarFromTheOriginStillReconstructs) {
  // The same stack 173 km from the origin: coordinates keep about 1e-11 mm
  // of precision there, and the square stack's many co-spherical points
  // break their ties differently, so the meshes differ (1807 against 1813
  // vertices) but not the shape: volume within 0.05 % of the stack's at the
  // origin (measured 0.011 %), its bounding box within 0.25 mm of the other's
  // (measured 0.15 mm: the smoothed corners follow the triangulation).
  const Vector3d offset(1e5, -1e5, 1e5);
  auto far = square_stack(4);
  for (auto& s : far.frames[0].slices) s.geometry.image_position_patient += offset;
  const auto r = reconstruct_frame(far, 0);
  const auto near = reconstruct_frame(square_stack(4), 0);
  EXPECT_TRUE(test_support::is_closed_sphere(r.mesh));
  EXPECT_NEAR(r.volume_ml, near.volume_ml, 5e-4 * near.volume_ml);
  const auto [lo_far, hi_far] = bounding_box(r.mesh.vertices);
  const auto [lo, hi] = bounding_box(near.mesh.vertices);
  EXPECT_LT((lo_far - offset - lo).norm(), 0.25);
  EXPECT_LT((hi_far - offset - hi).norm(), 0.25);
}

TEST(BadInput, ApexAxisAndSpikeParametersRoundTripAndAreChecked) {
  ReconParams p;
  p.cut.apex_axis_end_fraction = 0.7;
  p.low_angle.spike_angle_sum_deg = 90;
  p.low_angle.max_spike_volume_mm3 = 0.3;
  const ReconParams q = recon_params_from_json(to_json(p), "test");
  EXPECT_EQ(q.cut.apex_axis_end_fraction, 0.7);
  EXPECT_EQ(q.low_angle.spike_angle_sum_deg, 90);
  EXPECT_EQ(q.low_angle.max_spike_volume_mm3, 0.3);
  auto stack = square_stack(3);
  for (double bad : {0.0, 0.05, 1.5}) {
    ReconParams r;
    r.cut.apex_axis_end_fraction = bad;
    EXPECT_THROW(reconstruct_frame(stack, 0, r), InvalidInputError) << bad;
  }
}

TEST(Reconstruction, DenseContoursGiveTheVolumeOfOneMillimetreContours) {
  // Issue 37's scaling target: three slices of 200,000-point contours (a
  // traced or exported contour's density, 0.001 mm apart) against the same
  // curves at 1 mm point spacing. The stack thins them to
  // min_point_spacing_mm (0.1 mm) first, so the cut sees 0.1 mm measured
  // points against 1 mm ones. The cut's volumes agree within 0.1 % (0.01 %
  // measured); so does the final volume of the ellipse (0.004 %). On the D
  // the final volumes differ by 0.26 %: smoothing shrinks the cut surface by
  // 0.15 mL with 0.1 mm vertices on the measured planes against 0.08 mL
  // with 1 mm ones (the umbrella operator's shrinkage depends on the mesh's
  // resolution at the D's two corners); the bound 0.3 % is that measurement.
  using test_support::DenseShape;
  for (const auto shape : {DenseShape::Ellipse, DenseShape::D}) {
    const char* name = shape == DenseShape::D ? "D" : "ellipse";
    const ContourSet dense = test_support::dense_contour_set(shape, 200000);
    const ContourSet spaced = test_support::spaced_contour_set(shape, 1.0);
    const FrameReconstruction a = reconstruct_frame(dense, 0);
    const FrameReconstruction b = reconstruct_frame(spaced, 0);
    EXPECT_TRUE(test_support::is_closed_sphere(a.mesh)) << name;
    ASSERT_EQ(a.groups.size(), 1u);
    ASSERT_EQ(b.groups.size(), 1u);
    EXPECT_NEAR(a.groups[0].volume_cut_ml, b.groups[0].volume_cut_ml,
                1e-3 * b.groups[0].volume_cut_ml)
        << name;
    const double bound = shape == DenseShape::Ellipse ? 1e-3 : 3e-3;
    EXPECT_NEAR(a.volume_ml, b.volume_ml, bound * b.volume_ml) << name;
    // Disc summation on the 200,000-point polygons: the exact areas (pi a b,
    // or pi a^2 / 2) times the 10 mm spacing, to the polygons' area deficit
    // (below 1e-9 relative).
    double exact_ml = 0;
    for (const auto& ab : test_support::kDenseSemiAxes)
      exact_ml += (shape == DenseShape::Ellipse ? std::numbers::pi * ab[0] * ab[1]
                                                : std::numbers::pi * ab[0] * ab[0] / 2) *
                  10.0 / 1000.0;
    EXPECT_NEAR(a.disc_volume_ml, exact_ml, 1e-8 * exact_ml) << name;
  }
}

TEST(Reconstruction, APhantomsLabelMapReconstructsLikeItsRasterisedContours) {
  // Issue 37's acceptance: the phantom written as a NIfTI label map (an
  // oblique stack, 1.6 x 1.3 mm pixels, 9 mm slices), read back and
  // reconstructed, against the same phantom's rasterised contours through
  // the JSON model. The label map holds each voxel's slab coverage
  // thresholded at 1/2, the contours its sub-pixel 50 % iso-line: per
  // slice their areas differ by up to 1.7 % (39 % on a 6-pixel apical tip),
  // and the graph cut's volumes by 0.01-0.72 % on five configurations
  // (pixels, slice thickness, crescent, ellipsoid, outflow). Bound: 1 %
  // (the 0.5 % holds on three of the five). The surface lies where
  // the image is (RAS to LPS, the spacing order, the slice order): mean
  // vertex distance to the exact surface within 0.5 mm (measured 0.26-0.37).
  namespace fs = std::filesystem;
  const auto spec = test_support::oblique_crescent(1, phantoms::ContourMode::Rasterised, 20, 9);
  const auto series = test_support::exact_series(spec);
  const auto shape = series.truth.frame_shape(0);
  std::vector<SliceGeometry> stack;
  for (const auto& s : series.contours.frames[0].slices) stack.push_back(s.geometry);
  const fs::path file = fs::temp_directory_path() /
                        ("rvbench-phantom-labels-" + std::to_string(::getpid()) + ".nii.gz");
  write_nifti_label_volume(file,
                           phantoms::acquire_label_volume({shape.get()}, stack, spec.acquisition));
  const ContourSet labels = read_nifti_labels(file, parse_label_mapping("RV=1"));
  fs::remove(file);
  ASSERT_EQ(labels.frames.size(), 1u);
  const FrameReconstruction a = reconstruct_frame(labels, 0);
  const FrameReconstruction b = reconstruct_frame(series.contours, 0);
  EXPECT_TRUE(test_support::is_closed_sphere(a.mesh));
  EXPECT_NEAR(a.volume_ml, b.volume_ml, 0.01 * b.volume_ml);
  EXPECT_NEAR(a.disc_volume_ml, b.disc_volume_ml, 0.01 * b.disc_volume_ml);
  EXPECT_LT(test_support::mean_vertex_distance_mm(a.mesh, *shape), 0.5);
  // A label map written in the wrong patient space (x and y not flipped
  // from LPS to RAS) lands elsewhere: the check above would see it.
  ASSERT_GE(labels.frames[0].slices.size(), 2u);
  const SliceGeometry& g = labels.frames[0].slices[0].geometry;
  EXPECT_LT((g.image_position_patient - stack[0].image_position_patient).norm(), 1e-3);
  EXPECT_LT((g.row_direction - stack[0].row_direction).norm(), 1e-5);
  EXPECT_LT((g.column_direction - stack[0].column_direction).norm(), 1e-5);
}

TEST(Reconstruction, APhantomsRtstructReconstructsLikeItsContours) {
  // Issue 37's acceptance for RT structure sets: the phantom's contours
  // written as an RTSTRUCT with its image series (an oblique stack, 1.6 x
  // 1.3 mm pixels), read back and reconstructed, against the contour JSON.
  // The points come back to 1e-10 mm (16-character decimal strings, through
  // patient space), the disc volumes to 1e-11; the graph cut's volume moves
  // by up to 0.05 % (measured on three frames) under perturbations that
  // small: the Delaunay and the cut are not continuous in the points at
  // exact ties (rasterised points on pixel lines). Bound: 0.1 %.
  namespace fs = std::filesystem;
  const auto spec = test_support::oblique_crescent(1, phantoms::ContourMode::Rasterised);
  const auto series = test_support::exact_series(spec);
  const fs::path dir =
      fs::temp_directory_path() / ("rvbench-phantom-rtstruct-" + std::to_string(::getpid()));
  write_rtstruct(dir / "rs.dcm", dir / "images", series.contours);
  RtstructReadParams p;
  p.rois = parse_roi_mapping("RV=RV");
  p.images = dir / "images";
  const ContourSet rs = read_rtstruct(dir / "rs.dcm", p);
  fs::remove_all(dir);
  const FrameReconstruction a = reconstruct_frame(rs, 0);
  const FrameReconstruction b = reconstruct_frame(series.contours, 0);
  EXPECT_TRUE(test_support::is_closed_sphere(a.mesh));
  EXPECT_NEAR(a.volume_ml, b.volume_ml, 1e-3 * b.volume_ml);
  EXPECT_NEAR(a.disc_volume_ml, b.disc_volume_ml, 1e-9 * b.disc_volume_ml);
  const auto shape = series.truth.frame_shape(0);
  EXPECT_LT(test_support::mean_vertex_distance_mm(a.mesh, *shape), 0.5);
}
