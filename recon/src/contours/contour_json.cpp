#include <cmath>
#include <nlohmann/json.hpp>

#include "recon/contours/contour_io.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "rvbench/format_kind.h"
#include "rvbench/json_fields.h"

namespace rvbench::recon {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Context {
  std::string source;
  std::string at;  // "frame 3, slice 'sax-02'"
  std::string prefix() const { return "'" + source + "'" + (at.empty() ? "" : ": " + at); }
};

[[noreturn]] void fail(const Context& c, const std::string& what) {
  throw InvalidInputError(c.prefix() + ": " + what);
}

const json& field(const Context& c, const json& obj, const char* name) {
  if (!obj.is_object()) fail(c, "expected an object");
  auto it = obj.find(name);
  if (it == obj.end()) fail(c, std::string("missing field '") + name + "'");
  return *it;
}

double number(const Context& c, const json& v, const std::string& name) {
  if (!v.is_number())
    fail(c, "field '" + name + "' must be a number, got " + std::string(v.type_name()));
  return v.get<double>();
}

template <int N>
Eigen::Matrix<double, N, 1> vector_field(const Context& c, const json& obj, const char* name) {
  const json& v = field(c, obj, name);
  if (!v.is_array() || v.size() != N)
    fail(c,
         std::string("field '") + name + "' must be an array of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> out;
  for (int k = 0; k < N; ++k)
    out[k] = number(c, v[static_cast<std::size_t>(k)],
                    std::string(name) + "[" + std::to_string(k) + "]");
  return out;
}

// A misspelt optional field would otherwise be ignored without a word.
void known_keys(const Context& c, const json& obj, const std::set<std::string>& keys) {
  if (!obj.is_object()) fail(c, "expected an object");
  require_known_keys(obj, keys, c.prefix());
}

std::string string_field(const Context& c, const json& obj, const char* name) {
  const json& v = field(c, obj, name);
  if (!v.is_string())
    fail(c, std::string("field '") + name + "' must be a string, got " + v.type_name());
  return v.get<std::string>();
}

Contour parse_contour(const Context& cc, const json& jc) {
  Contour contour;
  known_keys(cc, jc, {"structure", "points_px", "closed"});
  contour.structure = string_field(cc, jc, "structure");
  if (jc.contains("closed")) {
    if (!jc["closed"].is_boolean()) fail(cc, "field 'closed' must be true or false");
    contour.closed = jc["closed"].get<bool>();
  }
  const json& pts = field(cc, jc, "points_px");
  if (!pts.is_array()) fail(cc, "field 'points_px' must be an array of [i, j] pairs");
  contour.points_px.reserve(pts.size());
  for (std::size_t p = 0; p < pts.size(); ++p) {
    if (!pts[p].is_array() || pts[p].size() != 2)
      fail(cc, "points_px[" + std::to_string(p) + "] must be an [i, j] pair");
    contour.points_px.emplace_back(
        number(cc, pts[p][0], "points_px[" + std::to_string(p) + "][0]"),
        number(cc, pts[p][1], "points_px[" + std::to_string(p) + "][1]"));
  }
  return contour;
}

Landmark parse_landmark(const Context& lc, const json& jl) {
  known_keys(lc, jl, {"name", "point_px"});
  Landmark l;
  l.name = string_field(lc, jl, "name");
  const json& p = field(lc, jl, "point_px");
  if (!p.is_array() || p.size() != 2) fail(lc, "field 'point_px' must be an [i, j] pair");
  l.point_px = {number(lc, p[0], "point_px[0]"), number(lc, p[1], "point_px[1]")};
  return l;
}

// Slice `si` of a frame; `c.at` names the frame.
Slice parse_slice(Context c, const json& js, int frame_index, std::size_t si) {
  c.at = "frame " + std::to_string(frame_index) + ", slices[" + std::to_string(si) + "]";
  Slice slice;
  slice.id = string_field(c, js, "id");
  c.at = "frame " + std::to_string(frame_index) + ", slice '" + slice.id + "'";
  known_keys(c, js,
             {"id", "view", "image_position_patient", "image_orientation_patient", "pixel_spacing",
              "slice_thickness_mm", "slice_location_mm", "contours", "landmarks"});
  if (js.contains("view")) {
    try {
      slice.view = slice_view_from_string(string_field(c, js, "view"));
    } catch (const InvalidInputError& e) {
      fail(c, e.what());
    }
  }
  auto& g = slice.geometry;
  g.image_position_patient = vector_field<3>(c, js, "image_position_patient");
  const auto iop = vector_field<6>(c, js, "image_orientation_patient");
  g.row_direction = iop.head<3>();
  g.column_direction = iop.tail<3>();
  g.pixel_spacing = vector_field<2>(c, js, "pixel_spacing");
  if (js.contains("slice_thickness_mm"))
    g.slice_thickness_mm = number(c, js["slice_thickness_mm"], "slice_thickness_mm");
  if (js.contains("slice_location_mm"))
    g.slice_location_mm = number(c, js["slice_location_mm"], "slice_location_mm");
  const json& contours = field(c, js, "contours");
  if (!contours.is_array()) fail(c, "field 'contours' must be an array");
  for (std::size_t ci = 0; ci < contours.size(); ++ci)
    slice.contours.push_back(
        parse_contour(Context{c.source, c.at + ", contour " + std::to_string(ci)}, contours[ci]));
  if (js.contains("landmarks")) {
    const json& marks = js["landmarks"];
    if (!marks.is_array()) fail(c, "field 'landmarks' must be an array");
    for (std::size_t li = 0; li < marks.size(); ++li)
      slice.landmarks.push_back(
          parse_landmark(Context{c.source, c.at + ", landmark " + std::to_string(li)}, marks[li]));
  }
  return slice;
}

Frame parse_frame(Context c, const json& jf, std::size_t fi) {
  c.at = "frames[" + std::to_string(fi) + "]";
  Frame frame;
  known_keys(c, jf, {"index", "time_ms", "slices"});
  const json& index = field(c, jf, "index");
  if (!index.is_number_integer()) fail(c, "field 'index' must be an integer");
  frame.index = index.get<int>();
  c.at = "frame " + std::to_string(frame.index);
  if (auto it = jf.find("time_ms"); it != jf.end() && !it->is_null())
    frame.time_ms = number(c, *it, "time_ms");
  const json& slices = field(c, jf, "slices");
  if (!slices.is_array()) fail(c, "field 'slices' must be an array");
  for (std::size_t si = 0; si < slices.size(); ++si)
    frame.slices.push_back(parse_slice(c, slices[si], frame.index, si));
  return frame;
}

}  // namespace

ContourSet parse_contours_json(const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {  // parse errors and number overflow (1e999)
    throw InvalidInputError("'" + source + "': not valid JSON (" + e.what() + ")");
  }
  Context c{source, ""};
  if (!doc.is_object()) fail(c, "top level must be a JSON object");
  require_format_kind(doc, "rvbench-contours", "'" + source + "'");
  known_keys(c, doc, {"format", "version", "metadata", "frames"});
  if (string_field(c, doc, "format") != "rvbench-contours")
    fail(c, "field 'format' must be \"rvbench-contours\"");
  const json& version = field(c, doc, "version");
  if (!version.is_number_integer()) fail(c, "field 'version' must be an integer");
  if (version.get<int>() != kContourFormatVersion)
    fail(c, "unknown schema version " + std::to_string(version.get<int>()) +
                " (this build reads version " + std::to_string(kContourFormatVersion) + ")");
  ContourSet set;
  set.source = source;
  if (auto it = doc.find("metadata"); it != doc.end()) {
    if (!it->is_object()) fail(c, "field 'metadata' must be an object of strings");
    for (const auto& [k, v] : it->items())
      set.metadata[k] = v.is_string() ? v.get<std::string>() : v.dump();
  }
  const json& frames = field(c, doc, "frames");
  if (!frames.is_array()) fail(c, "field 'frames' must be an array");
  for (std::size_t fi = 0; fi < frames.size(); ++fi)
    set.frames.push_back(parse_frame(c, frames[fi], fi));
  validate(set);
  return set;
}

ContourSet read_contours_json(const fs::path& path) {
  return parse_contours_json(read_text_file(path), path.string());
}

std::string contours_to_json(const ContourSet& set) {
  json doc;
  doc["format"] = "rvbench-contours";
  doc["version"] = kContourFormatVersion;
  doc["metadata"] = json::object();
  for (const auto& [k, v] : set.metadata) doc["metadata"][k] = v;
  doc["frames"] = json::array();
  for (const auto& f : set.frames) {
    json jf;
    jf["index"] = f.index;
    if (f.time_ms && std::isfinite(*f.time_ms)) jf["time_ms"] = *f.time_ms;
    jf["slices"] = json::array();
    for (const auto& s : f.slices) {
      const auto& g = s.geometry;
      json js;
      js["id"] = s.id;
      js["view"] = to_string(s.view);
      js["image_position_patient"] = {g.image_position_patient.x(), g.image_position_patient.y(),
                                      g.image_position_patient.z()};
      js["image_orientation_patient"] = {g.row_direction.x(),    g.row_direction.y(),
                                         g.row_direction.z(),    g.column_direction.x(),
                                         g.column_direction.y(), g.column_direction.z()};
      js["pixel_spacing"] = {g.pixel_spacing[0], g.pixel_spacing[1]};
      js["slice_thickness_mm"] = g.slice_thickness_mm;
      js["slice_location_mm"] = g.slice_location_mm;
      js["contours"] = json::array();
      for (const auto& contour : s.contours) {
        json jc;
        jc["structure"] = contour.structure;
        json pts = json::array();
        for (const auto& p : contour.points_px) pts.push_back({p[0], p[1]});
        jc["points_px"] = std::move(pts);
        if (!contour.closed) jc["closed"] = false;
        js["contours"].push_back(std::move(jc));
      }
      if (!s.landmarks.empty()) {
        js["landmarks"] = json::array();
        for (const auto& l : s.landmarks)
          js["landmarks"].push_back(
              {{"name", l.name}, {"point_px", {l.point_px[0], l.point_px[1]}}});
      }
      jf["slices"].push_back(std::move(js));
    }
    doc["frames"].push_back(std::move(jf));
  }
  // Readers hand over UTF-8; should a byte that is not reach here, it is
  // written as U+FFFD rather than failing the whole file.
  return doc.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

void write_contours_json(const fs::path& path, const ContourSet& contours) {
  write_file_atomically(path, contours_to_json(contours));
}

}  // namespace rvbench::recon
