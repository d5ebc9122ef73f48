// Phantom series: motion, truth, determinism, cohort.
#include <gtest/gtest.h>

#include "metrics/errors.h"
#include "phantoms/phantom.h"
#include "recon/contour_io.h"

using namespace rvbench;
using namespace rvbench::phantoms;

TEST(Series, VolumeCurveHitsTargetsAndTruthIsExact) {
  PhantomSpec spec;
  spec.motion.frames = 20;
  Subject s{"s", 'F', 30, 1.6, 900, 150, 60};
  const auto series = generate_series(spec, s);
  ASSERT_EQ(series.truth.frames.size(), 20u);
  EXPECT_NEAR(series.truth.frames[0].volume_ml, 150, 1e-9 * 150);
  const auto& es = series.truth.frames[static_cast<std::size_t>(series.truth.es_frame)];
  // ES at 0.38 RR falls between frames 7 and 8 of 20: volume within the curve's step.
  EXPECT_NEAR(es.volume_ml, 60, 2.0);
  EXPECT_TRUE(series.truth.es_frame == 7 || series.truth.es_frame == 8);
  // Truth of a moved frame equals the exact volume of the rebuilt shape.
  const auto shape = series.truth.frame_shape(series.truth.es_frame);
  EXPECT_NEAR(shape->volume_ml(), es.volume_ml, 1e-9 * es.volume_ml);
  EXPECT_NEAR(Solid::from_json(shape->to_json()["solid"]).volume_ml(), es.volume_ml, 1e-8 * es.volume_ml);
}

TEST(Series, SameSeedSameBytesOtherSeedOtherNoise) {
  PhantomSpec spec;
  spec.motion.frames = 3;
  spec.noise.radial_sd_mm = 1.0;
  spec.noise.shift_sd_mm = 1.0;
  Subject s{"s", 'M', 30, 1.9, 900, 180, 80};
  const auto a = recon::contours_to_json(generate_series(spec, s).contours);
  const auto b = recon::contours_to_json(generate_series(spec, s).contours);
  EXPECT_EQ(a, b);
  spec.seed = 2;
  EXPECT_NE(a, recon::contours_to_json(generate_series(spec, s).contours));
}

TEST(Series, ContoursRoundTripThroughJson) {
  PhantomSpec spec;
  spec.motion.frames = 2;
  const auto series = generate_series(spec, Subject{"s", 'F', 30, 1.6, 900, 0, 0});
  const auto text = recon::contours_to_json(series.contours);
  const auto back = recon::parse_contours_json(text, "memory");
  EXPECT_EQ(recon::contours_to_json(back), text);
}

TEST(Series, BadSpecIsRejected) {
  PhantomSpec spec;
  spec.motion.frames = 0;
  EXPECT_THROW(generate_series(spec, Subject{"s", 'F', 30, 1.6, 900, 0, 0}), InvalidInputError);
  EXPECT_THROW(spec_from_json(nlohmann::json{{"famly", "x"}}, "spec"), InvalidInputError);
  EXPECT_THROW(spec_from_json(nlohmann::json{{"acquisition", {{"mode", "fuzzy"}}}}, "spec"), InvalidInputError);
}

TEST(Cohort, PaperTableAndNormalVolumes) {
  auto subjects = paper_table1_subjects();
  ASSERT_EQ(subjects.size(), 10u);
  int female = 0;
  for (const auto& s : subjects) female += s.sex == 'F';
  EXPECT_EQ(female, 8);  // "80% female"
  draw_normal_volumes(subjects, 1);
  for (const auto& s : subjects) {
    const double mean = s.sex == 'M' ? 190 : 148, sd = s.sex == 'M' ? 33 : 35;
    EXPECT_LE(std::abs(s.edv_ml - mean), 2.5 * sd + 1e-9);
    EXPECT_GE(s.esv_ml, 0.25 * s.edv_ml - 1e-9);
    EXPECT_LE(s.esv_ml, 0.70 * s.edv_ml + 1e-9);
  }
}
