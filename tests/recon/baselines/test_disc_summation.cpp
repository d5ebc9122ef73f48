// Disc summation and incomplete frames (recon/baselines/disc_summation.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <thread>
#include <unordered_map>

#include "metrics/core/errors.h"
#include "metrics/validity.h"
#include "phantom_series.h"
#include "phantoms/phantom.h"
#include "recon/baselines/disc_summation.h"
#include "recon/contours/contour_io.h"
#include "recon/cut/delaunay.h"
#include "recon/cut/graph_cut.h"
#include "recon/geometry/polygon.h"
#include "recon/points/cut_planes.h"
#include "recon/points/medial_axis.h"
#include "recon/reconstruct.h"
#include "recon/stack/stack.h"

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
