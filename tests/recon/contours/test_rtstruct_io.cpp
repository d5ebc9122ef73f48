// DICOM RT Structure Sets (recon/contours/rtstruct_io.h): a contour set
// written with its image series reads back with the same frames, slices,
// geometry and points; without the images its planes become the slices;
// ROI names match case-insensitively; a missing ROI lists those present
// (tests/cli/rtstruct_crosscheck.py checks the files against pydicom).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "phantom_series.h"
#include "recon/contours/rtstruct_io.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "scratch.h"

using namespace rvbench;
using namespace rvbench::recon;
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

// Three frames of the crescent on an oblique stack with non-square pixels.
ContourSet phantom_set(int frames) {
  return test_support::exact_series(
             test_support::oblique_crescent(frames, phantoms::ContourMode::Exact, 25))
      .contours;
}

}  // namespace

TEST(RoiMapping, Syntax) {
  const RoiMapping m = parse_roi_mapping("RV = RV endo , LV=LV endocardium");
  ASSERT_EQ(m.structures.size(), 2u);
  EXPECT_EQ(m.structures[0], (std::pair<std::string, std::string>{"RV", "RV endo"}));
  EXPECT_EQ(m.structures[1].second, "LV endocardium");
  EXPECT_NE(test_support::invalid_input_message([] {
              parse_roi_mapping("RV");
            }).find("STRUCTURE=ROI NAME"),
            std::string::npos);
  EXPECT_NE(test_support::invalid_input_message([] { parse_roi_mapping("RV="); }).find("no ROI"),
            std::string::npos);
  EXPECT_NE(
      test_support::invalid_input_message([] { parse_roi_mapping("RV=a,RV=b"); }).find("twice"),
      std::string::npos);
}

TEST(Rtstruct, AWrittenSetReadsBackWithItsImages) {
  const fs::path dir = test_support::scratch_dir("rtstruct");
  const ContourSet set = phantom_set(3);
  write_rtstruct(dir / "rs.dcm", dir / "images", set);
  RtstructReadParams p;
  p.rois = parse_roi_mapping("RV=rv");  // case-insensitive
  p.images = dir / "images";
  const ContourSet back = read_rtstruct(dir / "rs.dcm", p);
  ASSERT_EQ(back.frames.size(), set.frames.size());
  for (std::size_t f = 0; f < set.frames.size(); ++f) {
    const Frame &a = set.frames[f], &b = back.frames[f];
    EXPECT_EQ(b.index, a.index);
    EXPECT_NEAR(b.time_ms.value_or(-1), a.time_ms.value_or(-2), 1e-6);
    ASSERT_EQ(b.slices.size(), a.slices.size());
    for (std::size_t s = 0; s < a.slices.size(); ++s) {
      const Slice &x = a.slices[s], &y = b.slices[s];
      // DS values keep 16 characters: about 1e-10 mm here.
      EXPECT_LT((x.geometry.image_position_patient - y.geometry.image_position_patient).norm(),
                1e-8);
      EXPECT_LT((x.geometry.row_direction - y.geometry.row_direction).norm(), 1e-10);
      EXPECT_LT((x.geometry.column_direction - y.geometry.column_direction).norm(), 1e-10);
      EXPECT_LT((x.geometry.pixel_spacing - y.geometry.pixel_spacing).norm(), 1e-12);
      ASSERT_EQ(y.contours.size(), x.contours.size()) << "frame " << f << " slice " << s;
      for (std::size_t c = 0; c < x.contours.size(); ++c) {
        EXPECT_EQ(y.contours[c].structure, "RV");
        ASSERT_EQ(y.contours[c].points_px.size(), x.contours[c].points_px.size());
        for (std::size_t q = 0; q < x.contours[c].points_px.size(); ++q)
          EXPECT_LT((y.contours[c].points_px[q] - x.contours[c].points_px[q]).norm(), 1e-8);
      }
    }
  }
  EXPECT_EQ(back.metadata.at("roi_mapping"), "RV=rv");
  // The same files again: the same bytes (UIDs derived from the contents).
  write_rtstruct(dir / "rs2.dcm", dir / "images2", set);
  EXPECT_EQ(read_text_file(dir / "rs.dcm"), read_text_file(dir / "rs2.dcm"));
  fs::remove_all(dir);
}

TEST(Rtstruct, WithoutImagesThePlanesAreTheSlices) {
  const fs::path dir = test_support::scratch_dir("rtstruct");
  const ContourSet set = phantom_set(1);
  write_rtstruct(dir / "rs.dcm", dir / "images", set);
  RtstructReadParams p;
  p.rois = parse_roi_mapping("RV=RV");
  const ContourSet back = read_rtstruct(dir / "rs.dcm", p);
  ASSERT_EQ(back.frames.size(), 1u);
  std::size_t contoured = 0;
  for (const auto& s : set.frames[0].slices) contoured += s.contours.empty() ? 0 : 1;
  ASSERT_EQ(back.frames[0].slices.size(), contoured);
  // Slice by slice (both ordered along the normal, up to its sign), the same
  // patient-space points.
  std::vector<const Slice*> drawn;
  for (const auto& s : set.frames[0].slices)
    if (!s.contours.empty()) drawn.push_back(&s);
  const Vector3d n = back.frames[0].slices[0].geometry.normal();
  std::sort(drawn.begin(), drawn.end(), [&](const Slice* a, const Slice* b) {
    return n.dot(a->geometry.image_position_patient) < n.dot(b->geometry.image_position_patient);
  });
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    const Slice& y = back.frames[0].slices[k];
    ASSERT_EQ(y.contours.size(), drawn[k]->contours.size());
    const auto& xa = drawn[k]->contours[0].points_px;
    const auto& ya = y.contours[0].points_px;
    ASSERT_EQ(xa.size(), ya.size());
    for (std::size_t q = 0; q < xa.size(); ++q)
      EXPECT_LT((pixel_to_patient(drawn[k]->geometry, xa[q]) - pixel_to_patient(y.geometry, ya[q]))
                    .norm(),
                1e-8);
  }
  EXPECT_NE(back.metadata.at("reader_notes").find("no image folder"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Rtstruct, ErrorsNameTheFileAndTheProblem) {
  const fs::path dir = test_support::scratch_dir("rtstruct");
  write_rtstruct(dir / "rs.dcm", dir / "images", phantom_set(1));
  RtstructReadParams p;
  p.rois = parse_roi_mapping("RV=RV endo");
  const std::string missing =
      test_support::invalid_input_message([&] { read_rtstruct(dir / "rs.dcm", p); });
  EXPECT_NE(missing.find("rs.dcm"), std::string::npos) << missing;
  EXPECT_NE(missing.find("no ROI named 'RV endo'"), std::string::npos) << missing;
  EXPECT_NE(missing.find("ROIs present: 'RV'"), std::string::npos) << missing;
  // An image file is not a structure set.
  p.rois = parse_roi_mapping("RV=RV");
  const fs::path image = *fs::directory_iterator(dir / "images");
  const std::string not_rs = test_support::invalid_input_message([&] { read_rtstruct(image, p); });
  EXPECT_NE(not_rs.find("not an RT Structure Set"), std::string::npos) << not_rs;
  // Images of another series: the references do not resolve.
  RtstructWriteParams other;
  other.patient_id = "someone-else";
  write_rtstruct(dir / "other.dcm", dir / "other-images", phantom_set(1), other);
  p.images = dir / "other-images";
  const std::string unresolved =
      test_support::invalid_input_message([&] { read_rtstruct(dir / "rs.dcm", p); });
  EXPECT_NE(unresolved.find("does not hold"), std::string::npos) << unresolved;
  EXPECT_THROW(read_rtstruct(dir / "none.dcm", p), IoError);
  fs::remove_all(dir);
}
