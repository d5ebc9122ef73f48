// Disc summation and incomplete frames (recon/baselines/disc_summation.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <thread>
#include <unordered_map>

#include "cut/delaunay.h"
#include "cut/graph_cut.h"
#include "metrics/validity.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "points/cut_planes.h"
#include "points/medial_axis.h"
#include "recon/baselines/disc_summation.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "rvbench/polygon.h"
#include "stack/stack.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;
using Eigen::Vector3d;
using test_support::accuracy_case;

TEST(DiscSummation, ShorteningAtEndSystoleIsNotAnIncompleteFrame) {
  // The phantom-accuracy study's 5 mm ellipsoid (150 / 60 mL, 10 frames):
  // at end-systole (frame 4) the apical slice loses its contour while
  // frames 3 and 5 keep it. That is motion, so the frame stays in ED/ES
  // detection (it used to be skipped, and ESV came out equal to EDV).
  const auto series = accuracy_case("ellipsoid", 5);
  auto count = [&](int f) {
    int n = 0;
    for (const auto& sl : series.contours.frame(f).slices) n += !sl.contours.empty();
    return n;
  };
  const int es = series.truth.es_frame;
  ASSERT_LT(count(es), std::min(count(es - 1), count(es + 1)));
  EXPECT_TRUE(incomplete_frames(series.contours).empty());
  // An observer who leaves out an interior slice, or two at one end, still
  // makes the frame incomplete.
  auto gap = series.contours;
  auto& slices = gap.frames[2].slices;
  slices[slices.size() / 2].contours.clear();
  auto ends = series.contours;
  auto& e = ends.frames[7].slices;
  std::size_t cleared = 0;
  for (auto it = e.rbegin(); it != e.rend() && cleared < 2; ++it)
    if (!it->contours.empty()) {
      it->contours.clear();
      ++cleared;
    }
  EXPECT_EQ(incomplete_frames(gap), std::vector<int>{2});
  EXPECT_EQ(incomplete_frames(ends), std::vector<int>{7});
}

TEST(DiscSummation, AFigureEightIsMeasuredByTheRegionTheStackKeeps) {
  // Three slices 8 mm apart of a bow tie (two triangles meeting at the
  // centre, drawn as one crossing contour), pixels 2 mm by 0.5 mm: its
  // shoelace lobes cancel (0 mL), while the stack repairs it to the outline
  // of the region it encloses, one 225 mm^2 triangle. Disc summation takes
  // that same region: the same area to rounding (the outline is traced on a
  // grid anchored at the contour's own bounds), so 3 x 225 x 8 mm^3 within
  // the tracing's 2 %.
  Frame f;
  for (int k = 0; k < 3; ++k) {
    Slice s;
    s.id = std::string("s").append(std::to_string(k));
    s.geometry.image_position_patient = {0, 0, 8.0 * k};
    s.geometry.pixel_spacing = {2.0, 0.5};
    s.contours.push_back({"RV", {{10, 10}, {40, 40}, {40, 10}, {10, 40}}});
    f.slices.push_back(s);
  }
  EXPECT_NEAR(contour_area_mm2(f.slices[0].contours[0], f.slices[0].geometry), 0.0, 1e-9);
  const auto ds = disc_summation_volume(f);
  const ContourStack stack = build_stack(f, StructureGroup{"RV", {"RV"}}, "test");
  ASSERT_EQ(stack.layers.size(), 3u);
  const double stack_area = signed_area(stack.layers[0].measured[0]);
  EXPECT_NEAR(ds.volume_ml * 1000 / (3 * 8.0), stack_area, 1e-9 * stack_area);
  EXPECT_NEAR(ds.volume_ml, 3 * 225 * 8.0 / 1000, 0.02 * 5.4);
  // Without the repair, the drawn contour's signed lobes cancel.
  DiscSummationParams raw;
  raw.repair_self_intersections = false;
  EXPECT_THROW(disc_summation_volume(f, raw), InvalidInputError);  // no slice has an area
}
