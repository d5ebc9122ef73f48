// The JSON contour reader: the example loads; bad input is named precisely.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <thread>
#include <unordered_map>

#include "cut/delaunay.h"
#include "cut/graph_cut.h"
#include "frame_stages.h"
#include "metrics/validity.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "points/cut_planes.h"
#include "points/medial_axis.h"
#include "recon/baselines/disc_summation.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"
#include "rvbench/polygon.h"
#include "stack/stack.h"
#include "test_paths.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;
using nlohmann::json;
namespace {
json example() {
  return json::parse(R"({"format":"rvbench-contours","version":1,"frames":[{"index":3,"slices":[
    {"id":"sax-07","image_position_patient":[0,0,0],"image_orientation_patient":[1,0,0,0,1,0],
     "pixel_spacing":[1.5,1.25],"slice_thickness_mm":8,
     "contours":[{"structure":"RV","points_px":[[0,0],[10,0],[10,10],[0,10]]}]}]}]})");
}

std::string error_of(const json& doc) {
  try {
    parse_contours_json(doc.dump(), "case.json");
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ContourJson, ExampleFileLoads) {
  const auto set = read_contours_json(test_paths::source_dir() + "/recon/examples/two-slices.json");
  ASSERT_EQ(set.frames.size(), 1u);
  ASSERT_EQ(set.frames[0].slices.size(), 2u);
  // Square of 40 x 40 pixels at 1.25 mm (columns) x 1.5 mm (rows): 50 x 60 mm.
  EXPECT_DOUBLE_EQ(
      contour_area_mm2(set.frames[0].slices[0].contours[0], set.frames[0].slices[0].geometry),
      3000.0);
}

TEST(ContourJson, ValidDocumentParses) { EXPECT_EQ(error_of(example()), ""); }

TEST(ContourJson, OpenPolylinesOnlyOnLongAxisSlices) {
  // A long-axis contour may be an open polyline ("closed": false, two
  // points at least); it is written back as such; on a short-axis slice it
  // is an error naming the slice.
  auto doc = example();
  auto& slice = doc["frames"][0]["slices"][0];
  slice["contours"][0]["closed"] = false;
  EXPECT_NE(error_of(doc).find("slice 'sax-07', contour 0 (RV): an open contour on a short-axis"),
            std::string::npos)
      << error_of(doc);
  slice["view"] = "LAX";
  slice["contours"][0]["points_px"] = json::parse("[[0, 0], [10, 5]]");
  EXPECT_EQ(error_of(doc), "");
  const auto set = parse_contours_json(doc.dump(), "case.json");
  EXPECT_FALSE(set.frames[0].slices[0].contours[0].closed);
  EXPECT_NE(contours_to_json(set).find("\"closed\":false"), std::string::npos);
  slice["contours"][0]["points_px"] = json::parse("[[0, 0]]");
  EXPECT_NE(error_of(doc).find("an open contour needs at least 2 points"), std::string::npos);
  slice["contours"][0]["closed"] = "no";
  EXPECT_NE(error_of(doc).find("'closed' must be true or false"), std::string::npos);
  // A closed contour's JSON carries no "closed" key: old files stay byte-identical.
  EXPECT_EQ(contours_to_json(parse_contours_json(example().dump(), "x")).find("closed"),
            std::string::npos);
}

TEST(ContourJson, ErrorsNameFileFrameSliceAndProblem) {
  auto doc = example();
  auto& slice = doc["frames"][0]["slices"][0];
  struct Case {
    std::function<void(json&)> edit;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](json& d) { d["version"] = 2; }, "unknown schema version 2"},
      {[](json& d) { d["format"] = "other"; }, "'format'"},
      {[](json& d) { d.erase("frames"); }, "missing field 'frames'"},
      {[](json& d) {
         d["frames"][0]["slices"][0]["image_orientation_patient"] = {1, 0, 0, 1, 0, 0};
       },
       "parallel"},
      {[](json& d) {
         d["frames"][0]["slices"][0]["image_orientation_patient"] = {1, 0, 0, 0.5, 0.5, 0};
       },
       "not unit length"},
      {[](json& d) {
         d["frames"][0]["slices"][0]["image_orientation_patient"] = {1, 0, 0, 0.6, 0.8, 0};
       },
       "not orthogonal"},
      {[](json& d) {
         d["frames"][0]["slices"][0]["pixel_spacing"] = {0, 1};
       },
       "PixelSpacing[0]"},
      {[](json& d) {
         d["frames"][0]["slices"][0]["pixel_spacing"] = {1, -2};
       },
       "PixelSpacing[1]"},
      {[](json& d) { d["frames"][0]["slices"][0]["pixel_spacing"] = "1.5"; },
       "'pixel_spacing' must be an array"},
      {[](json& d) {
         d["frames"][0]["slices"][0]["contours"][0]["points_px"] = {{0, 0}, {1, 1}};
       },
       "at least 3 points"},
      {[](json& d) { d["frames"][0]["slices"][0]["contours"][0]["points_px"][1][0] = "x"; },
       "must be a number"},
      {[](json& d) { d["frames"][0]["slices"][0]["contours"][0].erase("structure"); },
       "missing field 'structure'"},
      {[](json& d) { d["frames"][0]["slices"].push_back(d["frames"][0]["slices"][0]); },
       "appears twice"},
      {[](json& d) { d["frames"][0]["index"] = 1.5; }, "'index' must be an integer"},
  };
  (void)slice;
  for (const auto& c : cases) {
    json d = example();
    c.edit(d);
    const std::string msg = error_of(d);
    EXPECT_NE(msg.find(c.expected), std::string::npos) << "got: " << msg;
    EXPECT_NE(msg.find("case.json"), std::string::npos) << msg;
  }
  // Frame and slice are named for slice-level problems.
  json d = example();
  d["frames"][0]["slices"][0]["pixel_spacing"] = {0, 1};
  const std::string msg = error_of(d);
  EXPECT_NE(msg.find("frame 3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sax-07"), std::string::npos) << msg;
}

TEST(ContourJson, NonFiniteAndTruncatedInputs) {
  EXPECT_THROW(
      parse_contours_json("{\"format\": \"rvbench-contours\", \"version\": 1, \"fra", "t.json"),
      InvalidInputError);
  // JSON has no NaN literal: a NaN in the text is a parse error, not a number.
  std::string text = example().dump();
  text.replace(text.find("1.25"), 4, "NaN");
  EXPECT_THROW(parse_contours_json(text, "t.json"), InvalidInputError);
  // Huge numbers that overflow to infinity are rejected as non-finite.
  text = example().dump();
  text.replace(text.find("[10,0]"), 6, "[1e999,0]");
  try {
    parse_contours_json(text, "t.json");
    ADD_FAILURE() << "accepted an infinite coordinate";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.json"), std::string::npos);
  }
  EXPECT_THROW(read_contours_json("/nonexistent/file.json"), IoError);
}

TEST(RealData, EveryFrameOfBothBivmeCasesLoads) {
  for (const auto* name : {"bivme-patient1-dense", "bivme-patient1-sparse"}) {
    const auto set = read_contours(test_paths::shared_data() + "/" + name);
    EXPECT_EQ(set.frames.size(), 25u) << name;
    int lax = 0;
    for (const auto& f : set.frames) {
      EXPECT_GE(frame_point_sets(set, f.index).size(), 1u) << name << " frame " << f.index;
      // biv-me's long-axis contours are polylines, read as open ones.
      for (const auto& s : f.slices)
        for (const auto& c : s.contours)
          if (s.view == SliceView::LongAxis) {
            EXPECT_FALSE(c.closed) << name << " " << s.id << " " << c.structure;
            ++lax;
          }
    }
    EXPECT_GT(lax, 0) << name;
  }
  const auto dense = read_contours(test_paths::shared_data() + "/bivme-patient1-dense");
  int rv = 0;
  for (const auto& s : dense.frame(0).slices)
    if (s.view == SliceView::ShortAxis)
      for (const auto& c : s.contours) rv += c.structure == "RV";
  EXPECT_TRUE(rv == 13 || rv == 14) << rv;
  // Slices 18 and 19 are coplanar (one kept), slice 4 is off the stack.
  EXPECT_NE(dense.metadata.at("reader_notes").find("coplanar"), std::string::npos);
  EXPECT_NE(dense.metadata.at("reader_notes").find("slice 4"), std::string::npos);
  // Frame 6 holds 6 slices where its neighbours hold about 13: flagged, so
  // ED/ES detection skips it.
  const auto lacking = incomplete_frames(dense);
  EXPECT_NE(std::find(lacking.begin(), lacking.end(), 6), lacking.end());
  EXPECT_EQ(std::find(lacking.begin(), lacking.end(), 0), lacking.end());
  // The data notes: a short-axis disc summation (area x 8 mm) gives about
  // 250 mL at frame 0; our contour areas reproduce it within 2 %.
  const auto ds = disc_summation_volume(dense.frame(0));
  EXPECT_NEAR(ds.slice_spacing_mm, 8.0, 0.5);
  EXPECT_NEAR(ds.volume_ml, 250.0, 5.0);
}

TEST(RealData, LongAxisRvContoursAreOneOpenPolylineOpenAtTheValve) {
  // Dense: LAX_RV_ENDOCARDIAL on slices 1 and 2; sparse: LAX_RV_FREEWALL and
  // LAX_RV_SEPTUM on slices 7, 8 and 11, joined. Each becomes one open RV
  // polyline whose closing edge (last point to first) is its longest: on
  // dense slice 1 the 35.4 mm gap across the tricuspid valve, whose two
  // valve points lie 44.7 mm apart.
  for (const auto& [name, slices] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"bivme-patient1-dense", {"slice-1", "slice-2"}},
           {"bivme-patient1-sparse", {"slice-7", "slice-8", "slice-11"}}}) {
    const auto set = read_contours(test_paths::shared_data() + "/" + name);
    std::vector<std::string> found;
    for (const auto& s : set.frame(0).slices) {
      if (s.view != SliceView::LongAxis) continue;
      for (const auto& c : s.contours) {
        EXPECT_NE(c.structure.rfind("LAX_RV_FREEWALL", 0), 0u) << name << " " << s.id;
        if (c.structure != "RV") continue;
        found.push_back(s.id);
        EXPECT_FALSE(c.closed);
        std::vector<Eigen::Vector3d> p;
        for (const auto& ij : c.points_px) p.push_back(pixel_to_patient(s.geometry, ij));
        const double chord = (p.back() - p.front()).norm();
        for (std::size_t i = 0; i + 1 < p.size(); ++i)
          EXPECT_LE((p[i + 1] - p[i]).norm(), chord) << name << " " << s.id << " edge " << i;
        if (name == "bivme-patient1-dense" && s.id == "slice-1") {
          EXPECT_NEAR(chord, 35.4, 0.1);
        }
      }
    }
    EXPECT_EQ(found, slices) << name;
  }
}

TEST(RealData, ValveAndApexPointsAreKeptOnTheirSlices) {
  // biv-me's valve and apex points (one row per point) become landmarks of
  // the slice they were drawn on, in the slice's plane.
  for (const auto& [name, expected] :
       std::vector<std::pair<std::string, std::multiset<std::string>>>{
           {"bivme-patient1-dense",
            {"APEX_POINT", "AORTA_VALVE", "AORTA_VALVE", "MITRAL_VALVE", "MITRAL_VALVE",
             "MITRAL_VALVE", "MITRAL_VALVE", "MITRAL_VALVE", "MITRAL_VALVE", "TRICUSPID_VALVE",
             "TRICUSPID_VALVE"}},
           {"bivme-patient1-sparse",
            {"APEX_POINT", "AORTA_VALVE", "AORTA_VALVE", "MITRAL_VALVE", "MITRAL_VALVE",
             "MITRAL_VALVE", "MITRAL_VALVE", "MITRAL_VALVE", "MITRAL_VALVE", "PULMONARY_VALVE",
             "PULMONARY_VALVE", "TRICUSPID_VALVE", "TRICUSPID_VALVE"}}}) {
    const auto set = read_contours(test_paths::shared_data() + "/" + name);
    std::multiset<std::string> found;
    for (const auto& s : set.frame(0).slices)
      for (const auto& l : s.landmarks) found.insert(l.name);
    EXPECT_EQ(found, expected) << name;
  }
  // The dense case's two tricuspid points, 44.7 mm apart, on slice 1.
  const auto dense = read_contours(test_paths::shared_data() + "/bivme-patient1-dense");
  std::vector<Eigen::Vector3d> tv;
  for (const auto& s : dense.frame(0).slices)
    for (const auto& l : s.landmarks)
      if (l.name == "TRICUSPID_VALVE") {
        EXPECT_EQ(s.id, "slice-1");
        tv.push_back(pixel_to_patient(s.geometry, l.point_px));
      }
  ASSERT_EQ(tv.size(), 2u);
  EXPECT_NEAR((tv[0] - tv[1]).norm(), 44.7, 0.05);
}

TEST(ContourJson, LandmarksRoundTripAndBadOnesAreNamed) {
  ContourSet set;
  set.source = "mem";
  Frame f;
  Slice s;
  s.id = "lax-1";
  s.view = SliceView::LongAxis;
  s.landmarks.push_back({"TRICUSPID_VALVE", {12.25, 40.5}});
  f.slices.push_back(s);
  set.frames.push_back(f);
  const auto back = parse_contours_json(contours_to_json(set), "mem.json");
  ASSERT_EQ(back.frames.at(0).slices.at(0).landmarks.size(), 1u);
  EXPECT_EQ(back.frames[0].slices[0].landmarks[0].name, "TRICUSPID_VALVE");
  EXPECT_EQ(back.frames[0].slices[0].landmarks[0].point_px, Eigen::Vector2d(12.25, 40.5));
  auto text = nlohmann::json::parse(contours_to_json(set));
  text["frames"][0]["slices"][0]["landmarks"][0]["point_px"] = {1.0};
  try {
    parse_contours_json(text.dump(), "bad.json");
    FAIL() << "no error";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 0, slice 'lax-1', landmark 0"), std::string::npos)
        << e.what();
  }
  set.frames[0].slices[0].landmarks[0].point_px.x() = std::nan("");
  EXPECT_THROW(validate(set), InvalidInputError);
}

TEST(BivmeWriter, APhantomSeriesReadsBackPointForPoint) {
  // An oblique crescent's contours (RV, LV, LV_EPI) written as a biv-me
  // folder and read again: the same frames, slices and structures, every
  // point within 1e-9 mm (17 significant digits), the same disc volumes.
  const auto series =
      phantoms::generate_series(test_support::oblique_crescent(2, phantoms::ContourMode::Exact),
                                phantoms::Subject{"s", 'F', 30, 1.6, 900, 150, 60});
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rvbench-bivme-writer-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  write_bivme_folder(dir, series.contours);
  EXPECT_TRUE(std::filesystem::exists(dir / "GPFile_000.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir / "GPFile_001.txt"));
  const auto back = read_bivme_folder(dir);
  ASSERT_EQ(back.frames.size(), series.contours.frames.size());
  for (std::size_t f = 0; f < back.frames.size(); ++f) {
    // Slices without contours leave no guide points: the reader has no trace of them.
    Frame a = series.contours.frames[f];
    std::erase_if(a.slices, [](const Slice& sl) { return sl.contours.empty(); });
    const auto& b = back.frames[f];
    EXPECT_EQ(a.index, b.index);
    ASSERT_EQ(a.slices.size(), b.slices.size()) << "frame " << f;
    for (std::size_t k = 0; k < a.slices.size(); ++k) {
      ASSERT_EQ(a.slices[k].contours.size(), b.slices[k].contours.size());
      for (std::size_t c = 0; c < a.slices[k].contours.size(); ++c) {
        const auto& ca = a.slices[k].contours[c];
        const auto& cb = b.slices[k].contours[c];
        EXPECT_EQ(ca.structure, cb.structure);
        ASSERT_EQ(ca.points_px.size(), cb.points_px.size());
        for (std::size_t q = 0; q < ca.points_px.size(); ++q) {
          const auto pa = pixel_to_patient(a.slices[k].geometry, ca.points_px[q]);
          const auto pb = pixel_to_patient(b.slices[k].geometry, cb.points_px[q]);
          EXPECT_LT((pa - pb).norm(), 1e-9);
        }
      }
    }
    EXPECT_NEAR(disc_summation_volume(a).volume_ml, disc_summation_volume(b).volume_ml, 1e-9);
  }
  std::filesystem::remove_all(dir);
}

TEST(RealData, RvContoursStoredInPiecesAreJoined) {
  // Frame 24, slice 15 of the dense case: the free wall is stored in three
  // pieces (jumps of 84 and 45 mm). Joined by nearest ends the contour is
  // simple with the area of its neighbours; restarting after the largest
  // jump only left a chord that collapsed it to ~0 mm^2 and cut the stack
  // in two (119 mL against 212 mL by disc summation).
  const auto dense = read_contours(test_paths::shared_data() + "/bivme-patient1-dense");
  EXPECT_NE(dense.metadata.at("reader_notes").find("more than two pieces"), std::string::npos);
  const auto& frame = dense.frame(24);
  const auto stack = build_stack(frame, StructureGroup{"RV", {"RV"}}, dense.source);
  for (const auto& layer : stack.layers)
    for (const auto& c : layer.contours)
      EXPECT_GT(std::abs(signed_area(c)), 300.0) << "layer at " << layer.position_mm;
  for (const auto& w : stack.warnings) EXPECT_EQ(w.find("slice-15'"), std::string::npos) << w;
}
