// Label maps to contours: the 0.5 iso-line of each structure's mask
// (rvbench/iso_contour.h: VTK's 2D flying edges).
#include "recon/contours/label_map.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "rvbench/errors.h"
#include "rvbench/iso_contour.h"
#include "rvbench/polygon.h"
#include "text.h"

namespace rvbench::recon {
using Eigen::Vector2d;
using Eigen::Vector3d;

using text::lower;
using text::split_trimmed;
using text::trim;

LabelMapping parse_label_mapping(const std::string& text) {
  const std::string what = "label mapping '" + text + "'";
  const std::string preset = lower(trim(text));
  if (preset == "acdc") return parse_label_mapping("RV=1,LV=3,LV_EPI=2+3");
  if (preset == "mnms" || preset == "m&ms") return parse_label_mapping("RV=3,LV=1,LV_EPI=1+2");
  LabelMapping m;
  std::set<std::string> names;
  for (const auto& entry : split_trimmed(text, ',')) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos)
      throw InvalidInputError(what + ": '" + entry +
                              "' is not NAME=LABEL (presets: acdc, mnms; or e.g. RV=1,LV=3)");
    const std::string name = trim(entry.substr(0, eq));
    if (name.empty()) throw InvalidInputError(what + ": '" + entry + "' names no structure");
    if (!names.insert(name).second)
      throw InvalidInputError(what + ": structure '" + name + "' is given twice");
    std::vector<std::int32_t> labels;
    for (const auto& l : split_trimmed(entry.substr(eq + 1), '+')) {
      std::int32_t v = 0;
      const auto r = std::from_chars(l.data(), l.data() + l.size(), v);
      if (l.empty() || r.ec != std::errc() || r.ptr != l.data() + l.size())
        throw InvalidInputError(what + ": label '" + l + "' of '" + name + "' is not an integer");
      if (v == 0) throw InvalidInputError(what + ": label 0 is the background");
      labels.push_back(v);
    }
    m.structures.emplace_back(name, labels);
  }
  if (m.structures.empty()) throw InvalidInputError(what + ": no structures");
  return m;
}

std::string to_string(const LabelMapping& m) {
  std::string s;
  for (const auto& [name, labels] : m.structures) {
    if (!s.empty()) s += ',';
    s += name + '=';
    for (std::size_t k = 0; k < labels.size(); ++k) {
      if (k) s += '+';
      s += std::to_string(labels[k]);
    }
  }
  return s;
}

namespace {

// The geometry of slice k: equation (1) with the transform's columns.
SliceGeometry slice_geometry(const LabelVolume& v, int k) {
  const Eigen::Matrix4d& m = v.voxel_to_patient;
  SliceGeometry g;
  const Vector3d x = m.block<3, 1>(0, 0), y = m.block<3, 1>(0, 1), z = m.block<3, 1>(0, 2);
  g.image_position_patient = m.block<3, 1>(0, 3) + z * k;
  g.row_direction = x.normalized();
  // Orthogonal to X within validate()'s 1e-3: made exact for the model.
  g.column_direction = (y - g.row_direction * g.row_direction.dot(y)).normalized();
  g.pixel_spacing = {y.norm(), x.norm()};
  g.slice_thickness_mm = std::abs(g.normal().dot(z));
  g.slice_location_mm = g.normal().dot(g.image_position_patient);
  return g;
}

// The 0.5 iso-line of one mask (nx x ny, 0 or 1, row-major in i), padded
// by a ring of background so that every line closes, in (i, j).
std::vector<Polygon2> trace_mask(const std::vector<double>& mask, int nx, int ny) {
  ScalarGrid2 grid;
  grid.origin = {-1, -1};
  grid.nx = nx + 2;
  grid.ny = ny + 2;
  grid.values.assign(static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny), 0.0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      grid.values[static_cast<std::size_t>(j + 1) * static_cast<std::size_t>(grid.nx) +
                  static_cast<std::size_t>(i + 1)] =
          mask[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
               static_cast<std::size_t>(i)];
  return iso_contours(grid, 0.5, false);
}

// The loops around regions, counter-clockwise; holes (loops inside an odd
// number of others; iso_contours' orientation vote, a bilinear probe,
// misjudges a one-pixel hole) are dropped and counted.
std::vector<Polygon2> region_loops(std::vector<Polygon2> loops, int& holes) {
  std::vector<int> depth(loops.size(), 0);
  for (std::size_t a = 0; a < loops.size(); ++a)
    for (std::size_t b = 0; b < loops.size(); ++b)
      if (a != b && point_in_polygon(loops[a].front(), loops[b])) ++depth[a];
  std::vector<Polygon2> out;
  for (std::size_t a = 0; a < loops.size(); ++a) {
    if (depth[a] % 2 == 1) {
      ++holes;
      continue;
    }
    if (signed_area(loops[a]) < 0) std::reverse(loops[a].begin(), loops[a].end());
    out.push_back(std::move(loops[a]));
  }
  return out;
}

}  // namespace

ContourSet trace_label_volume(const LabelVolume& v, const LabelMapping& mapping,
                              const std::string& source) {
  validate(v, source);
  if (mapping.structures.empty())
    throw InvalidInputError("label map '" + source + "': the label mapping names no structure");
  ContourSet set;
  set.source = source;
  set.metadata["label_mapping"] = to_string(mapping);
  const int nx = v.size[0], ny = v.size[1], nz = v.size[2];
  std::map<std::string, int> holes, voxels;
  // Voxel counts per structure and frame, as the public benchmarks' own
  // evaluations measure volumes (count times the voxel's volume).
  const double voxel_ml = std::abs(v.voxel_to_patient.topLeftCorner<3, 3>().determinant()) / 1000;
  std::map<std::string, std::vector<double>> volumes;
  for (const auto& [name, labels] : mapping.structures)
    volumes[name].assign(static_cast<std::size_t>(v.frames), 0.0);
  std::vector<double> mask(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  for (int t = 0; t < v.frames; ++t) {
    Frame frame;
    frame.index = t;
    if (std::isfinite(v.frame_interval_ms) && v.frame_interval_ms > 0)
      frame.time_ms = t * v.frame_interval_ms;
    for (int k = 0; k < nz; ++k) {
      Slice slice;
      char id[32];
      std::snprintf(id, sizeof id, "sax-%02d", k);
      slice.id = id;
      slice.geometry = slice_geometry(v, k);
      for (const auto& [name, labels] : mapping.structures) {
        int count = 0;
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) {
            const bool in =
                std::find(labels.begin(), labels.end(), v.at(i, j, k, t)) != labels.end();
            mask[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                 static_cast<std::size_t>(i)] = in ? 1 : 0;
            count += in;
          }
        if (count == 0) continue;
        voxels[name] += count;
        volumes[name][static_cast<std::size_t>(t)] += count * voxel_ml;
        for (auto& loop : region_loops(trace_mask(mask, nx, ny), holes[name]))
          slice.contours.push_back({name, std::move(loop)});
      }
      frame.slices.push_back(std::move(slice));
    }
    set.frames.push_back(std::move(frame));
  }
  if (voxels.empty()) {
    std::set<std::int32_t> present(v.labels.begin(), v.labels.end());
    std::string list;
    int listed = 0;
    for (auto l : present) {
      if (++listed > 20) {
        list += ", ...";
        break;
      }
      list += (list.empty() ? "" : ", ") + std::to_string(l);
    }
    throw InvalidInputError("label map '" + source + "': no voxel carries a label of the mapping " +
                            to_string(mapping) + " (labels present: " + list + ")");
  }
  set.metadata["label_volumes_ml"] = nlohmann::json(volumes).dump();
  std::string notes;
  auto note = [&](const std::string& n) { notes += (notes.empty() ? "" : "; ") + n; };
  for (const auto& [name, labels] : mapping.structures) {
    if (!voxels.count(name)) note("no voxel carries " + name + "'s labels");
    if (holes[name] > 0)
      note(std::to_string(holes[name]) + " hole(s) in " + name + " regions filled");
  }
  if (!notes.empty()) set.metadata["reader_notes"] = notes;
  validate(set);
  return set;
}

}  // namespace rvbench::recon
