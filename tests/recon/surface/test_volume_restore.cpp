// Volume restoration (recon/src/surface/volume_restore.h): the facet deficit
// against a sphere's exact volume, the offset against its target, and the
// preset on a phantom against its truth.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mesh_checks.h"
#include "metrics/volume.h"
#include "phantom_series.h"
#include "recon/params.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "sphere_mesh.h"
#include "surface/volume_restore.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector3d;

using test_support::icosphere;

TEST(VolumeRestore, FacetDeficitOfAnInscribedSphereIsItsMissingVolume) {
  // A 20 mm sphere inscribed with 4 and 5 subdivisions of an icosahedron
  // (edges 1.4-1.8 and 0.7-0.9 mm): the PN patches give back 99.4 % and
  // 99.7 % of the volume it misses (measured). Bound: within 2 %.
  const double r = 20, exact = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  for (int levels : {4, 5}) {
    const TriangleMesh m = icosphere(r, levels);
    const double missing = exact - 1000 * mesh_volume_ml(m);
    const double d = facet_deficit_mm3(m);
    EXPECT_GT(missing, 0);
    EXPECT_NEAR(d, missing, 0.02 * missing) << levels << " levels: " << d << " of " << missing;
    RecordProperty("deficit_" + std::to_string(levels), std::to_string(d / missing));
  }
}

TEST(VolumeRestore, TheOffsetReachesItsTargetAndMovesTheSphereUniformly) {
  TriangleMesh m = icosphere(20, 4);
  const double target = 1000 * mesh_volume_ml(m) * 1.01;
  const auto [offset, iterations] = offset_to_volume(m, target, 4);
  EXPECT_NEAR(1000 * mesh_volume_ml(m), target, 1e-9 * target);
  EXPECT_GT(iterations, 0);
  // 1 % more volume on a sphere: about a third of a percent on the radius.
  EXPECT_NEAR(offset, 20 * (std::cbrt(1.01) - 1), 0.01);
  EXPECT_TRUE(test_support::is_closed_sphere(m));
}

TEST(VolumeRestore, PresetsAndTheirErrors) {
  EXPECT_FALSE(recon_params_from_json("paper", "t").volume_restore.enabled);
  EXPECT_FALSE(recon_params_from_json("default", "t").volume_restore.enabled);
  EXPECT_TRUE(recon_params_from_json("volume-restore", "t").volume_restore.enabled);
  const ReconParams p = recon_params_from_json(
      nlohmann::json{{"preset", "volume-restore"}, {"cut", {{"alpha_mm", 2.0}}}}, "t");
  EXPECT_TRUE(p.volume_restore.enabled);
  EXPECT_EQ(p.cut.alpha_mm, 2.0);
  EXPECT_THROW(recon_params_from_json("fancy", "t"), InvalidInputError);
  EXPECT_THROW(
      recon_params_from_json(nlohmann::json{{"volume_restore", {{"max_iterations", 0}}}}, "t"),
      InvalidInputError);
  // The paper preset is the defaults without the apical dome held inside
  // (recon/docs/decisions/end-domes.md), and nothing else.
  ReconParams paper;
  paper.cut.dome_inside = false;
  EXPECT_EQ(to_json(recon_params_from_json("paper", "t")), to_json(paper));
  EXPECT_TRUE(ReconParams{}.cut.dome_inside);
}

TEST(VolumeRestore, ThePresetBringsAPhantomsVolumeCloserToTruth) {
  // The ellipsoid at 8 mm, exact contours (ED of the 150 mL subject):
  // -0.145 % with the paper's parameters, +0.135 % restored (measured); the
  // restored surface a closed sphere whose triangles lie closer to the truth
  // (mean 0.164 -> 0.145 mm).
  const auto series = test_support::accuracy_case("ellipsoid", 8);
  const auto shape = series.truth.frame_shape(0);
  const double truth = series.truth.frames[0].volume_ml;
  const auto paper = reconstruct_frame(series.contours, 0, recon_params_from_json("paper", "t"));
  const auto vr =
      reconstruct_frame(series.contours, 0, recon_params_from_json("volume-restore", "t"));
  const double e_paper = 100 * (paper.volume_ml / truth - 1),
               e_vr = 100 * (vr.volume_ml / truth - 1);
  EXPECT_TRUE(vr.groups.at(0).volume_restore.restored);
  EXPECT_LT(std::abs(e_vr), std::abs(e_paper));
  EXPECT_TRUE(test_support::is_closed_sphere(vr.mesh));
  EXPECT_LE(test_support::mean_face_distance_mm(vr.mesh, *shape),
            test_support::mean_face_distance_mm(paper.mesh, *shape));
}
