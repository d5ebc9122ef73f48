// Label maps to contours (recon/contours/label_map.h): the mapping's syntax
// and presets, the 0.5 iso-line's exact area on pixel blocks, equation (1)
// from the voxel-to-patient transform, components, holes and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "recon/contours/label_map.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/polygon.h"
#include "scratch.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// nx x ny x nz, one frame, an oblique transform with 1.25 mm along i, 1.5 mm
// along j and 9 mm between slices (i and j orthogonal, k oblique to both).
LabelVolume blank(int nx = 30, int ny = 24, int nz = 3, int frames = 1) {
  LabelVolume v;
  v.size = {nx, ny, nz};
  v.frames = frames;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.5, Vector3d(0.3, -1, 0.6).normalized()).toRotationMatrix();
  v.voxel_to_patient.block<3, 1>(0, 0) = r.col(0) * 1.25;
  v.voxel_to_patient.block<3, 1>(0, 1) = r.col(1) * 1.5;
  v.voxel_to_patient.block<3, 1>(0, 2) = r.col(2) * 9.0 + r.col(0) * 0.4;
  v.voxel_to_patient.block<3, 1>(0, 3) = Vector3d(-60, 35, 12);
  v.labels.assign(static_cast<std::size_t>(nx * ny * nz * frames), 0);
  return v;
}

void fill(LabelVolume& v, int i0, int i1, int j0, int j1, int k, std::int32_t label, int t = 0) {
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) v.labels[v.index(i, j, k, t)] = label;
}

double area_px(const Contour& c) {
  Polygon2 p(c.points_px.begin(), c.points_px.end());
  return std::abs(signed_area(p));
}

}  // namespace

TEST(LabelMapping, PresetsAndExplicitLists) {
  // ACDC: 1 RV, 2 myocardium, 3 LV; M&Ms: 1 LV, 2 myocardium, 3 RV.
  EXPECT_EQ(to_string(parse_label_mapping("acdc")), "RV=1,LV=3,LV_EPI=2+3");
  EXPECT_EQ(to_string(parse_label_mapping(" ACDC ")), "RV=1,LV=3,LV_EPI=2+3");
  EXPECT_EQ(to_string(parse_label_mapping("mnms")), "RV=3,LV=1,LV_EPI=1+2");
  EXPECT_EQ(to_string(parse_label_mapping("RV=1, LV_EPI = 2+3")), "RV=1,LV_EPI=2+3");
  EXPECT_NE(
      test_support::invalid_input_message([] { parse_label_mapping("acdx"); }).find("NAME=LABEL"),
      std::string::npos);
  EXPECT_NE(test_support::invalid_input_message([] {
              parse_label_mapping("RV=one");
            }).find("not an integer"),
            std::string::npos);
  EXPECT_NE(
      test_support::invalid_input_message([] { parse_label_mapping("RV=1,RV=2"); }).find("twice"),
      std::string::npos);
  EXPECT_NE(
      test_support::invalid_input_message([] { parse_label_mapping("RV=0"); }).find("background"),
      std::string::npos);
  EXPECT_NE(test_support::invalid_input_message([] {
              parse_label_mapping("=1");
            }).find("names no structure"),
            std::string::npos);
  EXPECT_NE(test_support::invalid_input_message([] {
              parse_label_mapping("RV=1+");
            }).find("not an integer"),
            std::string::npos);
}

TEST(LabelMap, ABlockTracesToItsPixelAreaLessHalfAPixel) {
  // The 0.5 iso-line of a w x h block of pixels runs half a pixel outside
  // the outer pixel centres, its four corners cut by an eighth of a pixel
  // each: area w h - 1/2 pixels, exactly.
  LabelVolume v = blank();
  fill(v, 3, 12, 5, 11, 0, 1);  // 10 x 7
  fill(v, 3, 12, 5, 11, 1, 1);
  const ContourSet set = trace_label_volume(v, parse_label_mapping("RV=1"), "blocks.nii");
  ASSERT_EQ(set.frames.size(), 1u);
  const Frame& f = set.frames[0];
  ASSERT_EQ(f.slices.size(), 3u);
  EXPECT_EQ(f.slices[0].id, "sax-00");
  ASSERT_EQ(f.slices[0].contours.size(), 1u);
  EXPECT_TRUE(f.slices[2].contours.empty());
  EXPECT_NEAR(area_px(f.slices[0].contours[0]), 70 - 0.5, 1e-9);
  // Every traced point maps through equation (1) to the transform's point.
  for (int k = 0; k < 2; ++k)
    for (const auto& q : f.slices[static_cast<std::size_t>(k)].contours[0].points_px) {
      const Vector3d expected =
          (v.voxel_to_patient * Eigen::Vector4d(q.x(), q.y(), k, 1)).head<3>();
      EXPECT_LT(
          (pixel_to_patient(f.slices[static_cast<std::size_t>(k)].geometry, q) - expected).norm(),
          1e-9);
    }
  // PixelSpacing = [along j, along i]; the thickness is the slices' spacing
  // along the normal (the k axis is oblique).
  EXPECT_NEAR(f.slices[1].geometry.pixel_spacing[0], 1.5, 1e-12);
  EXPECT_NEAR(f.slices[1].geometry.pixel_spacing[1], 1.25, 1e-12);
  const Vector3d z = v.voxel_to_patient.block<3, 1>(0, 2);
  EXPECT_NEAR(f.slices[1].geometry.slice_thickness_mm,
              std::abs(f.slices[1].geometry.normal().dot(z)), 1e-12);
  EXPECT_NEAR(f.slices[1].geometry.slice_thickness_mm, 9.0, 1e-12);
  EXPECT_EQ(set.metadata.at("label_mapping"), "RV=1");
  // The voxel counts: 2 x 70 voxels of 1.25 x 1.5 mm pixels, and the volume
  // between slices is the determinant's (9 mm along the normal: the k axis'
  // in-plane part adds no volume).
  const auto volumes = nlohmann::json::parse(set.metadata.at("label_volumes_ml"));
  ASSERT_EQ(volumes["RV"].size(), 1u);
  EXPECT_NEAR(volumes["RV"][0].get<double>(), 140 * 1.25 * 1.5 * 9.0 / 1000, 1e-12);
}

TEST(LabelMap, ComponentsHolesUnionsAndFrames) {
  LabelVolume v = blank(30, 24, 2, 2);
  // Slice 0: two separate blocks of RV; a ring of label 2 around a block of
  // label 3 (myocardium around the LV cavity).
  fill(v, 1, 4, 1, 4, 0, 1);
  fill(v, 8, 10, 1, 3, 0, 1);
  fill(v, 14, 24, 8, 18, 0, 2);
  fill(v, 17, 21, 11, 15, 0, 3);
  // Frame 1: one RV block with a one-pixel hole.
  fill(v, 2, 8, 2, 8, 0, 1, 1);
  v.labels[v.index(5, 5, 0, 1)] = 0;
  v.frame_interval_ms = 40;
  const ContourSet set =
      trace_label_volume(v, parse_label_mapping("RV=1,LV=3,MYO=2,LV_EPI=2+3"), "mixed.nii");
  ASSERT_EQ(set.frames.size(), 2u);
  EXPECT_EQ(set.frames[1].time_ms.value_or(-1), 40.0);
  std::map<std::string, std::vector<double>> areas;
  for (const auto& c : set.frames[0].slices[0].contours) areas[c.structure].push_back(area_px(c));
  ASSERT_EQ(areas["RV"].size(), 2u);  // two components, two contours
  EXPECT_NEAR(areas["RV"][0] + areas["RV"][1], 16 - 0.5 + 9 - 0.5, 1e-9);
  ASSERT_EQ(areas["LV"].size(), 1u);
  EXPECT_NEAR(areas["LV"][0], 25 - 0.5, 1e-9);
  // The myocardium's hole (the cavity) is filled: its outer outline only.
  ASSERT_EQ(areas["MYO"].size(), 1u);
  EXPECT_NEAR(areas["MYO"][0], 121 - 0.5, 1e-9);
  ASSERT_EQ(areas["LV_EPI"].size(), 1u);  // 2 + 3: the union, no hole
  EXPECT_NEAR(areas["LV_EPI"][0], 121 - 0.5, 1e-9);
  // Frame 1's block: filled, the hole noted.
  ASSERT_EQ(set.frames[1].slices[0].contours.size(), 1u);
  EXPECT_NEAR(area_px(set.frames[1].slices[0].contours[0]), 49 - 0.5, 1e-9);
  // Per frame and structure: frame 0's RV 16 + 9 voxels, frame 1's 48.
  const auto volumes = nlohmann::json::parse(set.metadata.at("label_volumes_ml"));
  const double voxel_ml = 1.25 * 1.5 * 9.0 / 1000;
  EXPECT_NEAR(volumes["RV"][0].get<double>(), 25 * voxel_ml, 1e-12);
  EXPECT_NEAR(volumes["RV"][1].get<double>(), 48 * voxel_ml, 1e-12);
  EXPECT_NEAR(volumes["LV_EPI"][0].get<double>(), 121 * voxel_ml, 1e-12);
  EXPECT_EQ(volumes["LV"][1].get<double>(), 0.0);
  const std::string notes = set.metadata.at("reader_notes");
  EXPECT_NE(notes.find("hole(s) in RV regions filled"), std::string::npos) << notes;
  EXPECT_NE(notes.find("hole(s) in MYO regions filled"), std::string::npos) << notes;
}

TEST(LabelMap, ErrorsNameTheFileAndTheProblem) {
  LabelVolume v = blank();
  fill(v, 3, 6, 3, 6, 0, 2);
  fill(v, 3, 6, 3, 6, 1, 7);
  const std::string none = test_support::invalid_input_message(
      [&] { trace_label_volume(v, parse_label_mapping("RV=1"), "x.nii"); });
  EXPECT_NE(none.find("'x.nii'"), std::string::npos) << none;
  EXPECT_NE(none.find("labels present: 0, 2, 7"), std::string::npos) << none;

  LabelVolume singular = v;
  singular.voxel_to_patient.block<3, 1>(0, 2).setZero();
  EXPECT_NE(
      test_support::invalid_input_message([&] { validate(singular, "s.nii"); }).find("singular"),
      std::string::npos);
  LabelVolume sheared = v;
  sheared.voxel_to_patient.block<3, 1>(0, 1) += sheared.voxel_to_patient.block<3, 1>(0, 0) * 0.1;
  EXPECT_NE(test_support::invalid_input_message([&] { validate(sheared, "s.nii"); }).find("shears"),
            std::string::npos);
  LabelVolume short_data = v;
  short_data.labels.pop_back();
  EXPECT_NE(
      test_support::invalid_input_message([&] { validate(short_data, "s.nii"); }).find("holds"),
      std::string::npos);
  LabelVolume not_finite = v;
  not_finite.voxel_to_patient(0, 3) = std::nan("");
  EXPECT_NE(test_support::invalid_input_message([&] {
              validate(not_finite, "s.nii");
            }).find("not finite"),
            std::string::npos);
}
