// biv-me guide-point folders: GPFile_NNN.txt + SliceInfoFile.txt.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>

#include "recon/contours/contour_io.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"
#include "rvbench/image_geometry.h"

namespace rvbench::recon {
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

// Slice numbers are small integers; a double-to-int cast of anything else is undefined.
int parse_slice_id(const std::string& token, const std::string& where);

struct SliceInfo {
  int id = 0;
  SliceGeometry geometry;
};

double parse_number(const std::string& token, const std::string& where) {
  try {
    std::size_t used = 0;
    const double v = std::stod(token, &used);
    if (used != token.size() || !std::isfinite(v)) throw std::invalid_argument("bad");
    return v;
  } catch (const std::exception&) {
    throw InvalidInputError(where + ": '" + token + "' is not a finite number");
  }
}

int parse_slice_id(const std::string& token, const std::string& where) {
  const double v = parse_number(token, where);
  if (v != std::floor(v) || std::abs(v) > 1e6)
    throw InvalidInputError(where + ": slice id '" + token + "' is not an integer slice number");
  return static_cast<int>(v);
}

std::map<int, SliceInfo> parse_slice_info(std::istream& in, const std::string& name) {
  std::map<int, SliceInfo> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ss(line);
    std::vector<std::string> tok;
    for (std::string t; ss >> t;) tok.push_back(t);
    if (tok.empty()) continue;
    const std::string where = "'" + name + "' line " + std::to_string(line_no);
    SliceInfo info;
    bool have_id = false, have_pos = false, have_ori = false, have_spacing = false;
    for (std::size_t k = 0; k < tok.size(); ++k) {
      auto need = [&](std::size_t n) {
        if (k + n >= tok.size())
          throw InvalidInputError(where + ": '" + tok[k] + "' needs " + std::to_string(n) +
                                  " values");
      };
      if (tok[k] == "sliceID:" || tok[k] == "frameID:") {
        need(1);
        info.id = parse_slice_id(tok[k + 1], where);
        have_id = true;
      } else if (tok[k] == "ImagePositionPatient") {
        need(3);
        for (int d = 0; d < 3; ++d)
          info.geometry.image_position_patient[d] =
              parse_number(tok[k + 1 + static_cast<std::size_t>(d)], where);
        have_pos = true;
      } else if (tok[k] == "ImageOrientationPatient") {
        need(6);
        for (int d = 0; d < 3; ++d) {
          info.geometry.row_direction[d] =
              parse_number(tok[k + 1 + static_cast<std::size_t>(d)], where);
          info.geometry.column_direction[d] =
              parse_number(tok[k + 4 + static_cast<std::size_t>(d)], where);
        }
        have_ori = true;
      } else if (tok[k] == "PixelSpacing") {
        need(2);
        info.geometry.pixel_spacing = {parse_number(tok[k + 1], where),
                                       parse_number(tok[k + 2], where)};
        have_spacing = true;
      }
    }
    if (!(have_id && have_pos && have_ori && have_spacing))
      throw InvalidInputError(
          where +
          ": expected sliceID:, ImagePositionPatient, ImageOrientationPatient and PixelSpacing");
    // Four-decimal direction cosines: renormalise (after validating they are close).
    auto& g = info.geometry;
    if (std::abs(g.row_direction.norm() - 1) > 1e-2 ||
        std::abs(g.column_direction.norm() - 1) > 1e-2)
      throw InvalidInputError(where + ": ImageOrientationPatient vectors are not unit length");
    g.row_direction.normalize();
    g.column_direction =
        (g.column_direction - g.column_direction.dot(g.row_direction) * g.row_direction)
            .normalized();
    if (!out.emplace(info.id, info).second)
      throw InvalidInputError(where + ": slice " + std::to_string(info.id) + " appears twice");
  }
  if (out.empty()) throw InvalidInputError("'" + name + "': no slices");
  return out;
}

struct GuidePoint {
  Vector3d p;
  std::string type;
  int slice;
};

std::vector<GuidePoint> parse_gp_file(std::istream& in, const std::string& name) {
  std::vector<GuidePoint> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) continue;  // header
    std::istringstream ss(line);
    std::vector<std::string> tok;
    for (std::string t; std::getline(ss, t, '\t');)
      if (!t.empty()) tok.push_back(t);
    if (tok.empty()) continue;
    const std::string where = "'" + name + "' line " + std::to_string(line_no);
    if (tok.size() < 5)
      throw InvalidInputError(where + ": expected x y z type sliceID weight frame");
    GuidePoint g;
    for (int d = 0; d < 3; ++d) g.p[d] = parse_number(tok[static_cast<std::size_t>(d)], where);
    g.type = tok[3];
    g.slice = parse_slice_id(tok[4], where);
    out.push_back(g);
  }
  return out;
}

std::vector<Vector3d> drop_duplicates(const std::vector<Vector3d>& pts, double tol) {
  std::vector<Vector3d> out;
  for (const auto& p : pts)
    if (out.empty() || (p - out.back()).norm() > tol) out.push_back(p);
  while (out.size() > 1 && (out.front() - out.back()).norm() <= tol) out.pop_back();
  return out;
}

// The RV contour of a short-axis slice from its free-wall and septal
// polylines. Each is split where consecutive points jump more than
// `jump_mm` (the free wall usually once, where the septal part was cut out;
// in 34 of 906 slices of the dense case twice or more, its pieces stored out
// of order), and the pieces are chained into one loop: start with the
// longest, then repeatedly append the piece, in whichever direction, whose
// end is nearest to the chain's end. With one jump this is the free wall
// restarted after it, followed by the septum.
std::vector<Vector3d> join_rv_pieces(const std::vector<Vector3d>& fw,
                                     const std::vector<Vector3d>& sp, double jump_mm,
                                     int& piece_count) {
  auto split = [jump_mm](const std::vector<Vector3d>& line) {
    std::vector<std::vector<Vector3d>> out;
    for (const auto& p : line) {
      if (out.empty() || (p - out.back().back()).norm() > jump_mm) out.emplace_back();
      out.back().push_back(p);
    }
    return out;
  };
  auto pieces = split(fw);
  // A free wall whose last point is next to its first wraps around the
  // array's start: its last and first pieces are one.
  if (pieces.size() >= 2 && (fw.back() - fw.front()).norm() <= jump_mm) {
    pieces.back().insert(pieces.back().end(), pieces.front().begin(), pieces.front().end());
    pieces.erase(pieces.begin());
  }
  for (auto& piece : split(sp)) pieces.push_back(std::move(piece));
  piece_count = static_cast<int>(pieces.size());
  if (pieces.empty()) return {};
  std::size_t first = 0;
  for (std::size_t i = 1; i < pieces.size(); ++i)
    if (pieces[i].size() > pieces[first].size()) first = i;
  std::vector<Vector3d> chain = pieces[first];
  std::vector<bool> used(pieces.size(), false);
  used[first] = true;
  for (std::size_t round = 1; round < pieces.size(); ++round) {
    std::size_t best = 0;
    bool reverse = false;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      if (used[i]) continue;
      const double d_front = (pieces[i].front() - chain.back()).norm(),
                   d_back = (pieces[i].back() - chain.back()).norm();
      if (d_front < best_d) best_d = d_front, best = i, reverse = false;
      if (d_back < best_d) best_d = d_back, best = i, reverse = true;
    }
    used[best] = true;
    if (reverse)
      chain.insert(chain.end(), pieces[best].rbegin(), pieces[best].rend());
    else
      chain.insert(chain.end(), pieces[best].begin(), pieces[best].end());
  }
  return chain;
}

// A long-axis RV contour as drawn: a loop round the ventricle whose valve
// side is not drawn. Read as a cycle (its last point joined to its first),
// it is cut open at its longest edge, the valve: the polyline starts after
// that edge and ends before it, so that the reconstruction closes it by
// the valve chord (recon/src/stack/long_axis_sections.h).
std::vector<Vector3d> open_at_longest_gap(const std::vector<Vector3d>& loop) {
  if (loop.size() < 3) return loop;
  std::size_t longest = loop.size() - 1;  // the edge from the last point to the first
  double best = (loop.front() - loop.back()).norm();
  for (std::size_t i = 0; i + 1 < loop.size(); ++i) {
    const double d = (loop[i + 1] - loop[i]).norm();
    if (d > best) best = d, longest = i;
  }
  std::vector<Vector3d> out;
  for (std::size_t k = 1; k <= loop.size(); ++k) out.push_back(loop[(longest + k) % loop.size()]);
  return out;
}

}  // namespace

ContourSet read_bivme_folder(const fs::path& folder, const BivmeReadParams& params) {
  if (!fs::is_directory(folder)) throw IoError("'" + folder.string() + "' is not a folder");
  const fs::path info_path = folder / "SliceInfoFile.txt";
  const std::string info_text = read_text_file(info_path);
  std::vector<BivmeFrameText> files;
  const std::regex name(R"(GPFile_(\d+)\.txt)");
  for (const auto& e : fs::directory_iterator(folder)) {
    std::smatch m;
    const std::string fname = e.path().filename().string();
    if (std::regex_match(fname, m, name)) {
      if (m[1].length() > 6)
        throw InvalidInputError("'" + e.path().string() + "': frame number out of range");
      files.push_back({std::stoi(m[1]), e.path().string(), read_text_file(e.path())});
    }
  }
  if (files.empty()) throw InvalidInputError("'" + folder.string() + "': no GPFile_NNN.txt files");
  return parse_bivme(info_text, info_path.string(), files, folder.string(), params);
}

namespace {

using TypedPoints = std::map<std::string, std::vector<Vector3d>>;

// Each frame's guide points, and the short-axis points per slice (over all
// frames: stack orientation and coplanar slices are decided over all frames,
// so the decision is the same in every frame).
struct GuideFrames {
  std::map<int, std::vector<GuidePoint>> frames;
  std::map<int, std::size_t> sax_points_per_slice;
};
GuideFrames read_guide_frames(const std::vector<BivmeFrameText>& files,
                              const std::map<int, SliceInfo>& info) {
  GuideFrames g;
  for (const auto& file : files) {
    std::istringstream in(file.text);
    g.frames[file.index] = parse_gp_file(in, file.name);
    for (const auto& p : g.frames[file.index]) {
      if (!info.count(p.slice))
        throw InvalidInputError("'" + file.name + "': point on slice " + std::to_string(p.slice) +
                                ", which SliceInfoFile.txt does not list");
      if (p.type.rfind("SAX_", 0) == 0) ++g.sax_points_per_slice[p.slice];
    }
  }
  return g;
}

// Which slices form the short-axis stack (the normal most short-axis slices
// share), and which coplanar ones are dropped (the one with fewer points).
struct SliceRoles {
  std::set<int> stack, dropped;
};
SliceRoles slice_roles(const std::map<int, SliceInfo>& info, std::map<int, std::size_t>& sax_points,
                       const std::string& source, const BivmeReadParams& params,
                       std::vector<std::string>& notes) {
  std::vector<int> sax;
  for (const auto& [id, n] : sax_points) sax.push_back(id);
  if (sax.empty()) throw InvalidInputError("'" + source + "': no short-axis contours (SAX_*)");
  Vector3d stack_normal = info.at(sax[0]).geometry.normal();
  std::size_t best_votes = 0;
  const double cos_tol = std::cos(params.stack_angle_tolerance_deg * std::numbers::pi / 180);
  for (int a : sax) {
    const Vector3d n = info.at(a).geometry.normal();
    std::size_t votes = 0;
    for (int b : sax) votes += std::abs(n.dot(info.at(b).geometry.normal())) > cos_tol;
    if (votes > best_votes) {
      best_votes = votes;
      stack_normal = n;
    }
  }
  SliceRoles r;
  for (int id : sax) {
    if (std::abs(info.at(id).geometry.normal().dot(stack_normal)) > cos_tol) {
      r.stack.insert(id);
    } else {
      notes.push_back("slice " + std::to_string(id) +
                      " has short-axis contours but another orientation: held apart as LAX");
    }
  }
  for (int a : r.stack)
    for (int b : r.stack) {
      if (a >= b || r.dropped.count(a) || r.dropped.count(b)) continue;
      const auto& ga = info.at(a).geometry;
      const auto& gb = info.at(b).geometry;
      if (std::abs(stack_normal.dot(ga.image_position_patient - gb.image_position_patient)) <
          params.coplanar_tolerance_mm) {
        const int drop = sax_points[a] >= sax_points[b] ? b : a;
        r.dropped.insert(drop);
        notes.push_back("slices " + std::to_string(a) + " and " + std::to_string(b) +
                        " are coplanar: slice " + std::to_string(drop) + " dropped");
      }
    }
  return r;
}

std::vector<Vector3d> typed(const TypedPoints& types, const char* type, double tolerance_mm) {
  return types.count(type) ? drop_duplicates(types.at(type), tolerance_mm)
                           : std::vector<Vector3d>{};
}

// One slice's points of one frame as pixel coordinates, each checked to lie
// on the slice plane.
class SliceBuilder {
 public:
  SliceBuilder(const SliceInfo& si, std::string where, const BivmeReadParams& params)
      : si_(si), where_(std::move(where)), params_(params) {}

  std::vector<Eigen::Vector2d> to_pixels(const std::vector<Vector3d>& pts,
                                         const std::string& what) const {
    std::vector<Eigen::Vector2d> px;
    for (const auto& p : pts) {
      const double off = std::abs(distance_from_plane(si_.geometry, p));
      if (off > params_.plane_tolerance_mm)
        throw InvalidInputError(where_ + ": a " + what + " point lies " + std::to_string(off) +
                                " mm from the slice plane");
      px.push_back(patient_to_pixel(si_.geometry, p));
    }
    return px;
  }

  // Short axis: the RV from free wall and septum (`multi_piece` counts RV
  // contours stored in more than two pieces), the LV endo- and epicardium.
  void add_short_axis(const TypedPoints& types, Slice& slice, int& multi_piece) const {
    const double tol = params_.duplicate_tolerance_mm;
    int pieces = 0;
    std::vector<Vector3d> rv =
        join_rv_pieces(typed(types, "SAX_RV_FREEWALL", tol), typed(types, "SAX_RV_SEPTUM", tol),
                       params_.freewall_jump_mm, pieces);
    if (pieces > 2) ++multi_piece;
    rv = drop_duplicates(rv, tol);
    if (rv.size() >= 3) slice.contours.push_back({"RV", to_pixels(rv, "RV")});
    for (const auto& [type, structure] :
         {std::pair<std::string, std::string>{"SAX_LV_ENDOCARDIAL", "LV"},
          {"SAX_LV_EPICARDIAL", "LV_EPI"}}) {
      if (!types.count(type)) continue;
      auto pts = drop_duplicates(types.at(type), tol);
      if (pts.size() >= 3) slice.contours.push_back({structure, to_pixels(pts, type)});
    }
  }

  // Long axis: the RV endocardium, drawn whole or as free wall and septum,
  // as one open RV polyline (see open_at_longest_gap); the other contours
  // as the open polylines biv-me draws (the valve side open).
  void add_long_axis(const TypedPoints& types, Slice& slice) const {
    const double tol = params_.duplicate_tolerance_mm;
    std::vector<Vector3d> rv;
    if (types.count("LAX_RV_ENDOCARDIAL")) {
      rv = drop_duplicates(types.at("LAX_RV_ENDOCARDIAL"), tol);
    } else if (types.count("LAX_RV_FREEWALL") || types.count("LAX_RV_SEPTUM")) {
      int pieces = 0;
      rv = drop_duplicates(
          join_rv_pieces(typed(types, "LAX_RV_FREEWALL", tol), typed(types, "LAX_RV_SEPTUM", tol),
                         params_.freewall_jump_mm, pieces),
          tol);
    }
    rv = open_at_longest_gap(rv);
    if (rv.size() >= 3) slice.contours.push_back({"RV", to_pixels(rv, "LAX RV"), false});
    for (const auto& [type, pts0] : types) {
      if (type.rfind("LAX_RV_", 0) == 0 && type != "LAX_RV_EPICARDIAL") continue;
      if (type.rfind("LAX_", 0) != 0 && type.rfind("SAX_", 0) != 0) continue;
      auto pts = drop_duplicates(pts0, tol);
      if (pts.size() >= 3) slice.contours.push_back({type, to_pixels(pts, type), false});
    }
  }

  // Valve and apex points, kept on their slice.
  void add_landmarks(const TypedPoints& types, Slice& slice) const {
    for (const auto& [type, pts] : types) {
      const bool landmark = type == "APEX_POINT" ||
                            (type.size() > 6 && type.compare(type.size() - 6, 6, "_VALVE") == 0);
      if (!landmark) continue;
      for (const auto& px : to_pixels(pts, type)) slice.landmarks.push_back({type, px});
    }
  }

 private:
  const SliceInfo& si_;
  const std::string where_;
  const BivmeReadParams& params_;
};

}  // namespace

ContourSet parse_bivme(const std::string& slice_info_text, const std::string& slice_info_name,
                       std::vector<BivmeFrameText> files, const std::string& source,
                       const BivmeReadParams& params) {
  std::istringstream info_in(slice_info_text);
  const auto info = parse_slice_info(info_in, slice_info_name);
  std::sort(files.begin(), files.end(),
            [](const BivmeFrameText& a, const BivmeFrameText& b) { return a.index < b.index; });
  for (std::size_t k = 1; k < files.size(); ++k)
    if (files[k].index == files[k - 1].index)
      throw InvalidInputError("'" + files[k].name + "': frame " + std::to_string(files[k].index) +
                              " given twice");
  GuideFrames guide = read_guide_frames(files, info);
  std::vector<std::string> notes;
  const SliceRoles roles = slice_roles(info, guide.sax_points_per_slice, source, params, notes);

  ContourSet set;
  set.source = source;
  set.metadata["reader"] = "biv-me guide points";
  int multi_piece = 0;  // RV contours joined from more than two polylines
  for (const auto& [index, points] : guide.frames) {
    Frame frame;
    frame.index = index;
    std::map<int, TypedPoints> by_slice;
    for (const auto& g : points) by_slice[g.slice][g.type].push_back(g.p);
    for (const auto& [id, types] : by_slice) {
      if (roles.dropped.count(id)) continue;
      const SliceInfo& si = info.at(id);
      Slice slice;
      slice.id = "slice-" + std::to_string(id);
      slice.geometry = si.geometry;
      slice.view = roles.stack.count(id) ? SliceView::ShortAxis : SliceView::LongAxis;
      const SliceBuilder builder(
          si, "'" + source + "': frame " + std::to_string(index) + ", slice " + std::to_string(id),
          params);
      if (slice.view == SliceView::ShortAxis)
        builder.add_short_axis(types, slice, multi_piece);
      else
        builder.add_long_axis(types, slice);
      builder.add_landmarks(types, slice);
      if (!slice.contours.empty() || !slice.landmarks.empty())
        frame.slices.push_back(std::move(slice));
    }
    set.frames.push_back(std::move(frame));
  }
  if (multi_piece > 0)
    notes.push_back(std::to_string(multi_piece) +
                    " short-axis RV contours were stored in more than two pieces (free wall and "
                    "septum split at jumps); "
                    "joined by nearest ends");
  std::string joined;
  for (const auto& n : notes) joined += (joined.empty() ? "" : "; ") + n;
  set.metadata["reader_notes"] = joined;
  validate(set);
  return set;
}

}  // namespace rvbench::recon
