// Counting a label map's voxels (voxel count times voxel volume), as the
// public benchmarks' own evaluations measure volumes (ACDC: mask.sum() times
// the product of the voxel size), as a study method: a volume, no surface.
// Its input is what the label-map reader recorded (metadata
// "label_volumes_ml", recon/contours/label_map.h); other inputs fail their
// case with a message that says so.
#include <nlohmann/json.hpp>

#include "registry.h"
#include "rvbench/errors.h"

namespace rvbench::studies {
namespace {

class VoxelCountMethod : public MethodBackend {
 public:
  explicit VoxelCountMethod(std::string structure) : structure_(std::move(structure)) {}

  MethodOutput run(const MethodCase& c) const override {
    const auto it = c.contours.metadata.find("label_volumes_ml");
    if (it == c.contours.metadata.end())
      throw InvalidInputError("voxel-count: '" + c.contours.source +
                              "' is not a label map (no voxel counts were read with it)");
    const nlohmann::json volumes = nlohmann::json::parse(it->second, nullptr, false);
    if (!volumes.is_object() || !volumes.contains(structure_) || !volumes[structure_].is_array())
      throw InvalidInputError("voxel-count: label map '" + c.contours.source +
                              "' has no voxel counts for structure " + structure_);
    const auto& v = volumes[structure_];
    if (c.frame < 0 || static_cast<std::size_t>(c.frame) >= v.size() || !v[c.frame].is_number())
      throw InvalidInputError("voxel-count: label map '" + c.contours.source + "' has no frame " +
                              std::to_string(c.frame));
    MethodOutput out;
    out.volume_ml = v[static_cast<std::size_t>(c.frame)].get<double>();
    return out;
  }

 private:
  std::string structure_;
};

}  // namespace

MethodRegistration voxel_count_method() {
  return {"voxel-count", {"params"}, [](const MethodEntry& e) {
            std::string structure = "RV";
            if (e.json.contains("params")) {
              const auto& p = e.json["params"];
              const std::string where = e.where + "." + e.name + ".params";
              require_known_keys(p, {"structure"}, where);
              structure = field_or<std::string>(p, "structure", "RV", where);
            }
            return std::make_shared<const VoxelCountMethod>(std::move(structure));
          }};
}

}  // namespace rvbench::studies
