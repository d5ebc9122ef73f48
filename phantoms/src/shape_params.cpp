// Shape families by name, with their parameters from JSON.
#include <set>

#include "phantoms/shapes.h"
#include "rvbench/errors.h"

namespace rvbench::phantoms {
using Eigen::Vector3d;
using nlohmann::json;

namespace {

class Fields {
 public:
  Fields(const json& j, std::string where) : j_(j), where_(std::move(where)) {
    if (!j_.is_object()) throw InvalidInputError(where_ + ": parameters must be a JSON object");
  }
  ~Fields() noexcept(false) {
    if (std::uncaught_exceptions() > 0) return;
    for (const auto& [k, v] : j_.items())
      if (!seen_.count(k)) throw InvalidInputError(where_ + ": unknown parameter '" + k + "'");
  }
  void number(const char* key, double& out) {
    seen_.insert(key);
    if (!j_.contains(key)) return;
    if (!j_[key].is_number())
      throw InvalidInputError(where_ + ": parameter '" + key + "' must be a number");
    out = j_[key].get<double>();
  }
  template <int N>
  void vec(const char* key, Eigen::Matrix<double, N, 1>& out) {
    seen_.insert(key);
    if (!j_.contains(key)) return;
    const json& v = j_[key];
    if (!v.is_array() || v.size() != N)
      throw InvalidInputError(where_ + ": parameter '" + key + "' must be an array of " +
                              std::to_string(N) + " numbers");
    for (int i = 0; i < N; ++i) {
      if (!v[static_cast<std::size_t>(i)].is_number())
        throw InvalidInputError(where_ + ": parameter '" + key + "' must hold numbers");
      out[i] = v[static_cast<std::size_t>(i)].get<double>();
    }
  }
  void pose(Pose& p) {
    vec<3>("rotation_deg", p.rotation_deg);
    vec<3>("translation_mm", p.translation_mm);
  }
  void string(const char* key, std::string& out) {
    seen_.insert(key);
    if (!j_.contains(key)) return;
    if (!j_[key].is_string())
      throw InvalidInputError(where_ + ": parameter '" + key + "' must be a string");
    out = j_[key].get<std::string>();
  }
  const json& raw() const { return j_; }

 private:
  const json& j_;
  std::string where_;
  std::set<std::string> seen_;
};

void crescent_fields(Fields& f, CrescentRvParams& p) {
  f.vec<3>("outer_semi_axes_mm", p.outer_semi_axes_mm);
  f.vec<3>("septum_semi_axes_mm", p.septum_semi_axes_mm);
  f.vec<3>("septum_centre_mm", p.septum_centre_mm);
  f.number("base_height_mm", p.base_height_mm);
  f.number("base_tilt_deg", p.base_tilt_deg);
  f.pose(p.pose);
}

}  // namespace

std::vector<std::string> shape_families() {
  return {"ellipsoid", "truncated-ellipsoid", "crescent-rv", "rv-outflow", "mesh"};
}

std::unique_ptr<Shape> make_shape(const std::string& family, const json& params) {
  const std::string where = "shape '" + family + "'";
  if (family == "ellipsoid") {
    EllipsoidParams p;
    {
      Fields f(params, where);
      f.vec<3>("semi_axes_mm", p.semi_axes_mm);
      f.pose(p.pose);
    }
    return make_ellipsoid(p);
  }
  if (family == "truncated-ellipsoid") {
    TruncatedEllipsoidParams p;
    {
      Fields f(params, where);
      f.vec<3>("semi_axes_mm", p.semi_axes_mm);
      f.number("base_height_mm", p.base_height_mm);
      f.number("base_tilt_deg", p.base_tilt_deg);
      f.pose(p.pose);
    }
    return make_truncated_ellipsoid(p);
  }
  if (family == "crescent-rv") {
    CrescentRvParams p;
    {
      Fields f(params, where);
      crescent_fields(f, p);
    }
    return make_crescent_rv(p);
  }
  if (family == "rv-outflow") {
    RvOutflowParams p;
    {
      Fields f(params, where);
      crescent_fields(f, p.body);
      f.number("tract_radius_mm", p.tract_radius_mm);
      f.vec<3>("tract_start_mm", p.tract_start_mm);
      f.number("tract_tilt_deg", p.tract_tilt_deg);
      f.vec<2>("tract_heading", p.tract_heading);
      f.number("tract_length_mm", p.tract_length_mm);
    }
    return make_rv_outflow(p);
  }
  if (family == "mesh") {
    MeshShapeParams p;
    std::string path;
    {
      Fields f(params, where);
      f.string("path", path);
      f.vec<3>("long_axis", p.long_axis);
    }
    if (path.empty())
      throw InvalidInputError(where + ": parameter 'path' (a mesh file) is required");
    p.path = path;
    return make_mesh_shape(p);
  }
  std::string known;
  for (const auto& n : shape_families()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidInputError("unknown shape family '" + family + "' (known: " + known + ")");
}

}  // namespace rvbench::phantoms
