// Phantom series: motion, truth, determinism, cohort.
#include <gtest/gtest.h>

#include <cmath>

#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"
#include "rvbench/errors.h"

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
  EXPECT_NEAR(Solid::from_json(shape->to_json()["solid"]).volume_ml(), es.volume_ml,
              1e-8 * es.volume_ml);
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
  EXPECT_THROW(spec_from_json(nlohmann::json{{"acquisition", {{"mode", "fuzzy"}}}}, "spec"),
               InvalidInputError);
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

#include <cstdio>
#include <filesystem>

#include "metrics/mesh_io.h"
#include "recon/baselines/disc_summation.h"

TEST(Noise, ObserverPresetReproducesInterObserverVariability) {
  // Literature (DESIGN.md): inter-observer coefficient of variation of RV
  // volumes about 4-13 %, worst at ES. Two observers (seeds) contour the
  // paper's ten subjects; within-subject CV = SD(diff) / sqrt 2 / mean of the
  // disc-summation volumes. The preset of studies/paper-cohort.json
  // (bias 0.8 mm, radial 0.8 mm, shift 1 mm, basal drop 0.2) gives about 6 %
  // at ED and more at ES with these seeds.
  auto subjects = paper_table1_subjects();
  draw_normal_volumes(subjects, 1);
  double cv[2];
  for (int phase = 0; phase < 2; ++phase) {
    double sum_d2 = 0, sum_mean = 0;
    for (std::size_t k = 0; k < subjects.size(); ++k) {
      double v[2];
      for (int observer = 0; observer < 2; ++observer) {
        PhantomSpec spec;
        spec.noise.radial_sd_mm = 0.8;
        spec.noise.bias_sd_mm = 0.8;
        spec.noise.shift_sd_mm = 1.0;
        spec.noise.basal_drop_probability = 0.2;
        spec.motion.frames = 5;  // ED at frame 0, ES at frame 2 (phase 0.4): enough for two volumes
        spec.seed = 100 + static_cast<std::uint64_t>(observer);
        const auto s = generate_series(spec, subjects[k], static_cast<int>(k));
        const int f = phase == 0 ? s.truth.ed_frame : s.truth.es_frame;
        v[observer] = recon::disc_summation_volume(s.contours.frame(f)).volume_ml;
      }
      sum_d2 += (v[0] - v[1]) * (v[0] - v[1]);
      sum_mean += 0.5 * (v[0] + v[1]);
    }
    const double n = static_cast<double>(subjects.size());
    cv[phase] = 100 * std::sqrt(sum_d2 / (2 * n)) / (sum_mean / n);
    EXPECT_GE(cv[phase], 4.0) << (phase ? "ES" : "ED");
    EXPECT_LE(cv[phase], 13.0) << (phase ? "ES" : "ED");
  }
  EXPECT_GT(cv[1], cv[0]);  // worst at ES
}

TEST(MeshPhantom, VolumeSectionsAndDistancesOfAMeshFile) {
  const auto analytic = make_ellipsoid({Eigen::Vector3d(25, 20, 35), {}});
  const auto path = std::filesystem::temp_directory_path() / "rvbench_mesh_phantom_test.stl";
  write_mesh(path, analytic->reference_mesh(0.75));
  const auto mesh = make_mesh_shape({path, Eigen::Vector3d(0, 0, -1)});
  // The mesh's own volume is its truth; it differs from the analytic one by the
  // chordal deficit of a 0.75 mm mesh on radii >= 20 mm (< 0.5 %).
  EXPECT_NEAR(mesh->volume_ml(), analytic->volume_ml(), 0.005 * analytic->volume_ml());
  const Plane p = Plane::from_normal(Eigen::Vector3d(0, 0, 10), Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(mesh->section_area_mm2(p), analytic->section_area_mm2(p),
              0.01 * analytic->section_area_mm2(p));
  EXPECT_TRUE(mesh->inside(Eigen::Vector3d(0, 0, 0)));
  EXPECT_FALSE(mesh->inside(Eigen::Vector3d(30, 0, 0)));
  EXPECT_NEAR(mesh->closest_surface_point(Eigen::Vector3d(40, 0, 0)).signed_distance_mm, 15.0,
              0.05);
  EXPECT_NEAR((mesh->apex() - analytic->apex()).norm(), 0.0, 0.75);
  // A phantom series from the mesh: its contours reproduce the section areas.
  PhantomSpec spec;
  spec.family = "mesh";
  spec.shape_params = {{"path", path.string()}};
  spec.motion.frames = 2;
  const auto series = generate_series(spec, Subject{"m", 'F', 30, 1.6, 900, 0, 0});
  EXPECT_NEAR(series.truth.frames[0].volume_ml, mesh->volume_ml(), 1e-6 * mesh->volume_ml());
  std::filesystem::remove(path);
}
