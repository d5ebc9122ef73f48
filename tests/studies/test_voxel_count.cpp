// The voxel-count method (studies/src/methods/voxel_count.cpp): a label
// map's voxel volumes per frame, and a clear failure on other inputs.
#include <gtest/gtest.h>

#include "recon/contours/label_map.h"
#include "rvbench/errors.h"
#include "studies/method.h"

using namespace rvbench;
using namespace rvbench::studies;

namespace {
std::shared_ptr<const MethodBackend> voxel_count(const nlohmann::json& entry) {
  for (const auto& r : method_registry())
    if (r.kind == "voxel-count") return r.make(MethodEntry{entry, "v", "test (v)", "."});
  return nullptr;
}
}  // namespace

TEST(VoxelCount, CountsTheMapsVoxelsPerFrame) {
  LabelVolume v;
  v.size = {10, 8, 2};
  v.frames = 2;
  v.voxel_to_patient.diagonal() << 1.5, 1.25, 10, 1;
  v.labels.assign(10 * 8 * 2 * 2, 0);
  for (int i = 2; i < 6; ++i)
    for (int j = 1; j < 4; ++j) {
      v.labels[v.index(i, j, 0, 0)] = 1;  // 12 voxels in frame 0
      v.labels[v.index(i, j, 1, 1)] = 3;  // 12 voxels of label 3 in frame 1
    }
  v.labels[v.index(7, 7, 1, 1)] = 1;  // and one of label 1
  const ContourSet set =
      recon::trace_label_volume(v, recon::parse_label_mapping("RV=1,LV=3"), "m.nii");
  const auto m = voxel_count(nlohmann::json{{"name", "v"}, {"kind", "voxel-count"}});
  ASSERT_TRUE(m);
  const double voxel_ml = 1.5 * 1.25 * 10 / 1000;
  EXPECT_NEAR(m->run(MethodCase{set, 0, "."}).volume_ml, 12 * voxel_ml, 1e-12);
  EXPECT_NEAR(m->run(MethodCase{set, 1, "."}).volume_ml, 1 * voxel_ml, 1e-12);
  const auto lv = voxel_count(
      nlohmann::json{{"name", "v"}, {"kind", "voxel-count"}, {"params", {{"structure", "LV"}}}});
  EXPECT_NEAR(lv->run(MethodCase{set, 1, "."}).volume_ml, 12 * voxel_ml, 1e-12);
  EXPECT_THROW(m->run(MethodCase{set, 2, "."}), InvalidInputError);
}

TEST(VoxelCount, OtherInputsAndBadParamsAreClearErrors) {
  ContourSet contours;
  contours.source = "drawn.json";
  const auto m = voxel_count(nlohmann::json{{"name", "v"}, {"kind", "voxel-count"}});
  try {
    m->run(MethodCase{contours, 0, "."});
    FAIL() << "a contour file was counted";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("'drawn.json' is not a label map"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(voxel_count(nlohmann::json{
                   {"name", "v"}, {"kind", "voxel-count"}, {"params", {{"label", 1}}}}),
               InvalidInputError);
}
