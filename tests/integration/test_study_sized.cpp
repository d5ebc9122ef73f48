// Reconstructions at the size of a study: every frame of both real cases,
// and a shipped study's frame that needs the repair's fallback. Slow (tens
// of seconds), so they run in the release build only (label integration).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_map>

#include "frame_stages.h"
#include "mesh_checks.h"
#include "phantoms/phantom.h"
#include "recon/baselines/disc_summation.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "studies/study.h"
#include "test_paths.h"

using namespace rvbench;
using namespace rvbench::recon;

namespace {
// Issue 4: every frame of a real case reconstructs to a valid mesh from its
// short-axis contours (stack.long_axis off; the long-axis contours change
// base and apex, which disc summation does not see), and its volume agrees
// with disc summation on the same contours within 6 %
// (measured: dense -4.4 to +2.9 %, sparse -3.3 to +0.1 %; the two methods
// differ at the base and apex, where the slab convention and the dome
// extrapolation part ways).
// Where remeshing folded, the faces kept out of its main pass are refined on
// their own except near refined faces that folded too: on the dense case
// 201 of 844 kept faces stay cut facets; giving up on a frame's refinement
// at the first fold among its refined faces left them all unrefined (792).
struct KeptFaces {
  int kept = 0, unrefined = 0;
};
// With the long-axis contours (the defaults), issue 36: every frame valid
// and genus 0, every short-axis contour point as above.
KeptFaces every_frame_reconstructs(const char* name, bool long_axis) {
  KeptFaces k;
  const auto set = read_contours(test_paths::shared_data() + "/" + name);
  EXPECT_EQ(set.frames.size(), 25u);
  ReconParams params;
  params.stack.long_axis = long_axis;
  for (const auto& frame : set.frames) {
    const auto r = reconstruct_frame(set, frame.index, params);
    EXPECT_TRUE(r.validity.valid())
        << name << " frame " << frame.index << ": " << r.validity.summary();
    if (long_axis) {
      EXPECT_EQ(r.validity.genus, 0) << name << " frame " << frame.index;
    } else {
      EXPECT_NEAR(r.volume_ml, r.disc_volume_ml, 0.06 * r.disc_volume_ml)
          << name << " frame " << frame.index;
    }
    // Every measured contour point has a mesh vertex within 5 mm (2.5
    // target edges; the worst found otherwise is 3.1 mm, dense frame 10),
    // or the frame warns that its slice's contour was left out: dense
    // frame 9's apical contour (slice-7, 27 mm from the next one's centre)
    // lies 15-19 mm from the surface and must not go without a word.
    {
      std::unordered_map<long long, std::vector<Eigen::Vector3d>> grid;
      auto key = [](const Eigen::Vector3d& x, int di, int dj, int dk) {
        return ((static_cast<long long>(std::floor(x.x() / 5.0)) + di) * 73856093LL) ^
               ((static_cast<long long>(std::floor(x.y() / 5.0)) + dj) * 19349663LL) ^
               ((static_cast<long long>(std::floor(x.z() / 5.0)) + dk) * 83492791LL);
      };
      for (const auto& v : r.mesh.vertices) grid[key(v, 0, 0, 0)].push_back(v);
      for (const auto& ps : frame_point_sets(set, frame.index, params))
        for (std::size_t i = 0; i < ps.points.size(); ++i) {
          // Short-axis contour points: a long-axis contour drawn in another
          // breath-hold may lie 4-12 mm from them (recon/docs/long-axis.md).
          if (ps.kinds[i] != PointKind::Measured || ps.plane_of_point[i] < 0) continue;
          const Eigen::Vector3d& x = ps.points[i];
          bool near = false;
          for (int di = -1; di <= 1 && !near; ++di)
            for (int dj = -1; dj <= 1 && !near; ++dj)
              for (int dk = -1; dk <= 1 && !near; ++dk) {
                auto it = grid.find(key(x, di, dj, dk));
                if (it == grid.end()) continue;
                for (const auto& v : it->second) near = near || (v - x).norm() <= 5.0;
              }
          if (near) continue;
          char at[32];
          std::snprintf(at, sizeof at, "at %.1f mm",
                        ps.planes[static_cast<std::size_t>(ps.plane_of_point[i])].position_mm);
          bool warned = false;
          for (const auto& w : r.warnings)
            warned = warned || (w.find("is not connected") != std::string::npos &&
                                w.find(at) != std::string::npos);
          EXPECT_TRUE(warned)
              << name << " frame " << frame.index << ": measured point " << i << " (plane " << at
              << ") is more than 5 mm from the surface and no warning names its slice";
          if (!warned) break;
        }
    }
    for (const auto& g : r.groups) {
      EXPECT_LE(g.remesh.unrefined_kept_faces, g.remesh.kept_faces);
      if (!g.remesh.refined_kept) {
        EXPECT_EQ(g.remesh.unrefined_kept_faces, g.remesh.kept_faces);
      }
      k.kept += g.remesh.kept_faces;
      k.unrefined += g.remesh.unrefined_kept_faces;
    }
  }
  return k;
}
}  // namespace

TEST(RealData, EveryDenseFrameReconstructsToAValidMesh) {
  const KeptFaces k = every_frame_reconstructs("bivme-patient1-dense", false);
  EXPECT_GT(k.kept, 0);  // the dense case folds in a few frames
  EXPECT_LT(k.unrefined, k.kept / 2);
}
TEST(RealData, EverySparseFrameReconstructsToAValidMesh) {
  every_frame_reconstructs("bivme-patient1-sparse", false);
}
TEST(RealData, EveryFrameReconstructsWithLongAxisToAValidGenusZeroMesh) {
  every_frame_reconstructs("bivme-patient1-dense", true);
  every_frame_reconstructs("bivme-patient1-sparse", true);
}

// Where the blunt rule that weighs filling against emptying cannot make the
// surface manifold, the repair runs again with the fallback rule, which may
// fill tets held outside (recon/docs/decisions/manifold-repair-blunt-rule.md). The sensitivity
// study's ablation without interpolated layers (tets spanning whole 8 mm gaps) needs it on two
// frames; this is one, subject-01 with a 3 mm breath-hold shift, frame 0 (168.10 mL, as before the
// change).
TEST(TetTopology, BluntRepairFallsBackToFillingHeldTets) {
  const auto study = studies::read_study(test_paths::source_dir() + "/studies/sensitivity.json");
  const auto variant = std::find_if(study.variants.begin(), study.variants.end(),
                                    [](const auto& v) { return v.name == "shift-3mm"; });
  const auto method = std::find_if(study.methods.begin(), study.methods.end(), [](const auto& m) {
    return m.name == "graph-cut-no-interpolation";
  });
  ASSERT_NE(variant, study.variants.end());
  ASSERT_NE(method, study.methods.end());
  const auto series = phantoms::generate_series(variant->spec, study.subjects.at(0), 0);
  const FrameReconstruction r =
      reconstruct_frame(series.contours, 0, *studies::graph_cut_params(*method));
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_TRUE(r.groups[0].cut.repair.repair_filled_held);
  EXPECT_TRUE(test_support::is_closed_sphere(r.mesh)) << r.validity.summary();
  EXPECT_EQ(r.validity.genus, 0);
  EXPECT_NEAR(r.volume_ml, 168.10, 0.01);
  // With interpolated layers (the default) the same frame needs no fallback.
  EXPECT_FALSE(reconstruct_frame(series.contours, 0).groups.at(0).cut.repair.repair_filled_held);
}
