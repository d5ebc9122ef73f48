// Breath-hold correction (recon/src/stack/breath_hold.h) on phantoms whose
// short-axis shifts are known: the noise model draws each slice's shift
// from (seed, subject, slice), so the test draws the same numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "phantoms/noise.h"
#include "phantoms/phantom.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "stack/breath_hold.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector2d;

namespace {

phantoms::PhantomSpec spec_with(const char* family, double sa_shift_sd, phantoms::ContourMode mode,
                                std::vector<double> angles = {0, 60, 120}) {
  phantoms::PhantomSpec spec;
  spec.family = family;
  spec.motion.frames = 1;
  spec.acquisition.mode = mode;
  spec.noise.shift_sd_mm = sa_shift_sd;
  spec.long_axis.angles_deg = std::move(angles);
  return spec;
}

const phantoms::Subject kSubject{"s", 'F', 30, 1.6, 900, 150, 60};

// The shift the noise model gave slice k (apply_observer_noise: y drawn first).
Vector2d true_shift(const phantoms::PhantomSpec& spec, std::size_t k) {
  std::mt19937_64 rng(phantoms::derive_seed(spec.seed, {1, 0, k}));
  const double y = spec.noise.shift_sd_mm * phantoms::standard_normal(rng);
  const double x = spec.noise.shift_sd_mm * phantoms::standard_normal(rng);
  return {x, y};
}

// RMS over the estimated slices of estimate - truth, and how many there were.
std::pair<double, int> rms_error(const phantoms::PhantomSpec& spec, const BreathHoldResult& r,
                                 const Frame& frame) {
  double s = 0;
  int n = 0;
  for (const auto& est : r.slices) {
    if (!est.estimated) continue;
    std::size_t k = 0;
    while (frame.slices[k].id != est.slice_id) ++k;
    s += (est.shift_mm - true_shift(spec, k)).squaredNorm();
    ++n;
  }
  return {n ? std::sqrt(s / n) : NAN, n};
}

}  // namespace

TEST(BreathHold, ExactContoursRecoverTwoMillimetreShifts) {
  // 2 mm SD per axis and slice, exact contours, three long-axis planes as
  // the reference. Target: within 0.5 mm RMS of the truth. Exact contours
  // sampled every 0.5 mm leave chords 0.03 mm inside the curve, so the
  // estimate is exact to well under that target (measured below).
  for (const char* family : {"crescent-rv", "rv-outflow", "ellipsoid"}) {
    const auto spec = spec_with(family, 2.0, phantoms::ContourMode::Exact);
    const auto series = phantoms::generate_series(spec, kSubject);
    const auto& frame = series.contours.frames[0];
    const auto r = estimate_breath_hold_shifts(frame, family);
    EXPECT_EQ(r.lax_slices, 3) << family;
    const auto [rms, n] = rms_error(spec, r, frame);
    EXPECT_GE(n, 8) << family;
    EXPECT_LT(rms, 0.1) << family;
    for (const auto& s : r.slices)
      if (s.estimated) {
        EXPECT_LT(s.rms_after_mm, s.rms_before_mm + 1e-9) << family << " " << s.slice_id;
      }
    RecordProperty(std::string(family) + "_rms_mm", std::to_string(rms));
  }
}

TEST(BreathHold, RasterisedContoursStayWithinHalfAMillimetre) {
  // Rasterised on 1.46 mm pixels, both views: the traced curves differ from
  // the exact sections by a fraction of a pixel. Target 0.5 mm RMS.
  const auto spec = spec_with("crescent-rv", 2.0, phantoms::ContourMode::Rasterised);
  const auto series = phantoms::generate_series(spec, kSubject);
  const auto& frame = series.contours.frames[0];
  const auto [rms, n] = rms_error(spec, estimate_breath_hold_shifts(frame, "c"), frame);
  EXPECT_GE(n, 8);
  EXPECT_LT(rms, 0.5);
  RecordProperty("rasterised_rms_mm", std::to_string(rms));
}

TEST(BreathHold, UnshiftedSlicesStayAndApplyingUndoesTheShift) {
  const auto clean_spec = spec_with("crescent-rv", 0.0, phantoms::ContourMode::Exact);
  const auto clean = phantoms::generate_series(clean_spec, kSubject).contours.frames[0];
  for (const auto& s : estimate_breath_hold_shifts(clean, "c").slices)
    if (s.estimated) {
      EXPECT_LT(s.shift_mm.norm(), 0.05) << s.slice_id;
    }
  // Applying the estimates to the shifted frame brings its contours back.
  const auto spec = spec_with("crescent-rv", 2.0, phantoms::ContourMode::Exact);
  const auto shifted = phantoms::generate_series(spec, kSubject).contours.frames[0];
  const auto r = estimate_breath_hold_shifts(shifted, "c");
  const Frame corrected = apply_breath_hold_shifts(shifted, r);
  for (std::size_t k = 0; k < clean.slices.size(); ++k) {
    if (clean.slices[k].view != SliceView::ShortAxis || clean.slices[k].contours.empty()) continue;
    const bool estimated = [&] {
      for (const auto& s : r.slices)
        if (s.slice_id == clean.slices[k].id) return s.estimated;
      return false;
    }();
    if (!estimated) continue;
    const auto& a = clean.slices[k].contours[0].points_px;
    const auto& b = corrected.slices[k].contours[0].points_px;
    ASSERT_EQ(a.size(), b.size());
    // 0.1 mm on 1.46 mm pixels.
    EXPECT_LT((a[a.size() / 3] - b[b.size() / 3]).norm(), 0.1 / 1.46) << clean.slices[k].id;
  }
}

TEST(BreathHold, NoLongAxisParallelPlanesAndTooFewCrossings) {
  // SA only: nothing estimated, no warning.
  const auto sa = phantoms::generate_series(
                      spec_with("crescent-rv", 2.0, phantoms::ContourMode::Exact, {}), kSubject)
                      .contours.frames[0];
  const auto none = estimate_breath_hold_shifts(sa, "c");
  EXPECT_TRUE(none.warnings.empty());
  for (const auto& s : none.slices) EXPECT_FALSE(s.estimated);
  // A LAX slice parallel to the SA planes is named in a warning and left out.
  Frame f = phantoms::generate_series(spec_with("crescent-rv", 2.0, phantoms::ContourMode::Exact),
                                      kSubject)
                .contours.frames[0];
  Slice parallel;
  for (const auto& s : f.slices)
    if (s.view == SliceView::ShortAxis && !s.contours.empty()) {
      parallel = s;
      break;
    }
  parallel.id = "lax-parallel";
  parallel.view = SliceView::LongAxis;
  f.slices.push_back(parallel);
  const auto r = estimate_breath_hold_shifts(f, "case.json");
  EXPECT_EQ(r.lax_slices, 3);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("'case.json': frame 0, slice 'lax-parallel'"), std::string::npos)
      << r.warnings[0];
  // One LAX plane: every crossing lies on one line, no shift can be fixed.
  const auto one = phantoms::generate_series(
                       spec_with("crescent-rv", 2.0, phantoms::ContourMode::Exact, {0}), kSubject)
                       .contours.frames[0];
  for (const auto& s : estimate_breath_hold_shifts(one, "c").slices) {
    EXPECT_FALSE(s.estimated) << s.slice_id;
    EXPECT_FALSE(s.note.empty());
  }
  BreathHoldParams bad;
  bad.huber_mm = 0;
  EXPECT_THROW(estimate_breath_hold_shifts(f, "c", bad), InvalidInputError);
}

TEST(BreathHold, CorrectedReconstructionHasTheUnshiftedVolume) {
  // The crescent at 8 mm with 2 mm SD shifts per short-axis slice and
  // three long-axis views, with points.breath_hold_correction: the result
  // records the shifts it applied, and the surface comes back to the true
  // one (the distances below). The volume alone cannot show the correction:
  // in-plane shifts hardly change it (measured 149.67 mL unshifted, 149.93
  // shifted, 149.41 corrected); the correction must keep it within 0.3 % of
  // the unshifted reconstruction's (measured 0.17 %).
  const auto clean = phantoms::generate_series(
      spec_with("crescent-rv", 0.0, phantoms::ContourMode::Exact), kSubject);
  const auto shifted = phantoms::generate_series(
      spec_with("crescent-rv", 2.0, phantoms::ContourMode::Exact), kSubject);
  ReconParams off, on;
  on.points.breath_hold_correction = true;
  const auto r0 = reconstruct_frame(clean.contours, 0, off);
  const auto r1 = reconstruct_frame(shifted.contours, 0, off);
  const auto r2 = reconstruct_frame(shifted.contours, 0, on);
  EXPECT_FALSE(r1.breath_hold.has_value());
  ASSERT_TRUE(r2.breath_hold.has_value());
  EXPECT_EQ(r2.breath_hold->lax_slices, 3);
  EXPECT_NEAR(r2.volume_ml, r0.volume_ml, 0.003 * r0.volume_ml)
      << "unshifted " << r0.volume_ml << ", shifted " << r1.volume_ml;
  const auto shape = clean.truth.frame_shape(0);
  auto mean_distance = [&](const TriangleMesh& m) {
    double s = 0;
    for (const auto& v : m.vertices)
      s += std::abs(shape->closest_surface_point(v).signed_distance_mm);
    return s / static_cast<double>(m.vertices.size());
  };
  const double d0 = mean_distance(r0.mesh), d1 = mean_distance(r1.mesh),
               d2 = mean_distance(r2.mesh);
  // Measured: 0.059 mm unshifted, 1.215 shifted, 0.196 corrected. What
  // stays is the basal slice and the two most apical ones, crossed by one
  // long-axis plane only (their shift cannot be fixed and is left alone).
  EXPECT_LT(d2, 0.25 * d1);
  EXPECT_GT(d1, 5 * d0);
  RecordProperty("volumes_ml", std::to_string(r0.volume_ml) + " " + std::to_string(r1.volume_ml) +
                                   " " + std::to_string(r2.volume_ml));
  RecordProperty("mean_distance_mm",
                 std::to_string(d0) + " " + std::to_string(d1) + " " + std::to_string(d2));
}
