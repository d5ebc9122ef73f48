// rvbench measure and rvbench agree.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <regex>
#include <sstream>

#include "commands.h"
#include "metrics/agreement.h"
#include "metrics/distance.h"
#include "metrics/mesh_io.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "metrics/volume.h"
#include "phantoms/phantom.h"
#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"

namespace rvbench::cli {
using nlohmann::json;

namespace {
json summary_json(const QualitySummary& s) {
  return {{"min", s.min}, {"mean", s.mean}, {"max", s.max},
          {"p05", s.p05}, {"p50", s.p50},   {"p95", s.p95}};
}
json distance_json(const SurfaceDistance& d) {
  return {{"hausdorff_mm", d.hausdorff_mm},
          {"mesh_to_reference_max_mm", d.a_to_b_max_mm},
          {"reference_to_mesh_max_mm", d.b_to_a_max_mm},
          {"mean_mm", d.mean_mm},
          {"rms_mm", d.rms_mm},
          {"p95_mm", d.p95_mm},
          {"bound_mm", d.bound_mm},
          {"samples", d.samples}};
}
std::string p_text(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", p);
  return std::string(buf) + (p < 1e-4 ? " (P<0.0001)" : "");
}
}  // namespace

json measure_json(const TriangleMesh& mesh, const MeshValidity& v) {
  json j;
  j["vertices"] = mesh.vertices.size();
  j["triangles"] = mesh.triangles.size();
  j["validity"] = {{"valid", v.valid()},
                   {"closed", v.closed()},
                   {"manifold", v.manifold()},
                   {"oriented", v.oriented()},
                   {"outward", v.outward},
                   {"boundary_edges", v.boundary_edges},
                   {"non_manifold_edges", v.non_manifold_edges},
                   {"non_manifold_vertices", v.non_manifold_vertices},
                   {"inconsistent_edges", v.inconsistent_edges},
                   {"self_intersecting_pairs", v.self_intersecting_pairs},
                   {"degenerate_faces", v.degenerate_faces},
                   {"components", v.components},
                   {"euler_characteristic", v.euler_characteristic},
                   {"genus", v.genus},
                   {"summary", v.summary()}};
  j["area_mm2"] = mesh_area_mm2(mesh);
  if (v.closed() && v.oriented())
    j["volume_ml"] = mesh_volume_ml(mesh);
  else
    j["volume_ml"] = nullptr;  // an open mesh has no volume: explicit, never a number
  const auto q = mesh_quality(mesh);
  json jq;
  for (const auto& [name, s] : q.summary) jq[name] = summary_json(s);
  jq["share_min_angle_30"] = q.share_min_angle_30;
  jq["count_min_angle_below_10"] = q.count_min_angle_below_10;
  jq["angle_histogram_5deg"] = q.angle_histogram.counts;
  jq["radius_ratio_histogram"] = {{"lo", q.radius_ratio_histogram.lo},
                                  {"hi", q.radius_ratio_histogram.hi},
                                  {"counts", q.radius_ratio_histogram.counts}};
  j["quality"] = jq;
  return j;
}

namespace {

// The truth frame a mesh is compared with: --frame, else the frame its file
// name states (frame_NNN.*), else the only frame the truth holds. A frame the
// truth does not hold, or a mesh that does not say which frame it is, is an
// error: comparing it with another frame's truth gives a wrong number.
int measured_frame(const std::string& mesh, int option, const phantoms::Truth& truth) {
  static const std::regex named(R"(^frame_([0-9]+)\.[A-Za-z]+$)");
  std::smatch m;
  const std::string name = std::filesystem::path(mesh).filename().string();
  const int from_name = std::regex_match(name, m, named) ? std::stoi(m[1].str()) : -1;
  if (truth.frames.empty()) throw InvalidInputError("the truth file holds no frames");
  int frame = option;
  if (frame < 0) frame = from_name;
  if (frame < 0 && truth.frames.size() == 1) frame = truth.frames.front().index;
  if (frame < 0)
    throw InvalidInputError("'" + mesh +
                            "': give --frame: the file name does not say which of the " +
                            std::to_string(truth.frames.size()) + " frames of the truth it is");
  if (option >= 0 && from_name >= 0 && option != from_name)
    std::cerr << "warning: '" << mesh << "' is named for frame " << from_name
              << ", compared with frame " << option << " (--frame)\n";
  for (const auto& f : truth.frames)
    if (f.index == frame) return frame;
  throw InvalidInputError("'" + mesh + "': the truth holds no frame " + std::to_string(frame) +
                          " (frames " + std::to_string(truth.frames.front().index) + "-" +
                          std::to_string(truth.frames.back().index) + ")");
}

}  // namespace

void add_measure_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "measure", "Volume, area, validity, quality and distances of a mesh (JSON out)");
  struct Options {
    std::string mesh, reference, phantom, out, distances, algorithm = "subdivision";
    int frame = -1;
    double bound = 0.05, spacing = 0.5;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("mesh", o->mesh, "Mesh file (.vtp .stl .ply .obj .off)")->required();
  cmd->add_option("--reference", o->reference, "Reference mesh for surface distances");
  cmd->add_option("--phantom", o->phantom,
                  "Phantom truth.json: distances to the exact surface, volume error");
  cmd->add_option("--frame", o->frame,
                  "Phantom frame (default: the NNN of a mesh named frame_NNN.*, as rvbench recon "
                  "writes them; required for other names when the truth holds several frames)");
  cmd->add_option("--bound", o->bound, "Hausdorff error bound between meshes (mm)");
  cmd->add_option("--hausdorff-algorithm", o->algorithm,
                  "Hausdorff between meshes: subdivision (default) or cgal (CGAL's bounded-error, "
                  "a cross-check)")
      ->check(CLI::IsMember({"subdivision", "cgal"}));
  cmd->add_option("--spacing", o->spacing, "Area sample spacing (mm)");
  cmd->add_option("--out", o->out, "Write the JSON here as well as to stdout");
  cmd->add_option("--write-distances", o->distances,
                  "Write the mesh with per-vertex distance_mm (.vtp)");
  cmd->callback([o] {
    if (!o->reference.empty() && !o->phantom.empty())
      throw InvalidInputError("give --reference or --phantom, not both");
    TriangleMesh mesh = read_mesh(o->mesh);
    const auto v = check_validity(mesh);
    json j = measure_json(mesh, v);
    j["mesh"] = o->mesh;
    SurfaceDistanceParams p;
    p.hausdorff_bound_mm = o->bound;
    p.hausdorff_algorithm =
        o->algorithm == "cgal" ? HausdorffAlgorithm::Cgal : HausdorffAlgorithm::Subdivision;
    p.sample_spacing_mm = o->spacing;
    std::vector<double> per_vertex;
    if (!o->reference.empty()) {
      const auto d = surface_distance(mesh, read_mesh(o->reference), p);
      j["reference"] = o->reference;
      j["distance"] = distance_json(d);
      per_vertex = d.vertex_distance_mm;
    } else if (!o->phantom.empty()) {
      const auto truth = phantoms::read_truth(o->phantom);
      const int frame = measured_frame(o->mesh, o->frame, truth);
      const auto shape = truth.frame_shape(frame);
      const double edge = 0.75;
      const auto samples = shape->surface_samples(edge);
      const auto d = surface_distance_to_truth(
          mesh,
          [&](const Eigen::Vector3d& x) {
            return shape->closest_surface_point(x).signed_distance_mm;
          },
          shape->distance_bound_mm(), samples, edge * std::sqrt(3.0), p);
      j["phantom"] = o->phantom;
      j["frame"] = frame;
      j["distance"] = distance_json(d);
      double truth_ml = 0;
      for (const auto& f : truth.frames)
        if (f.index == frame) truth_ml = f.volume_ml;
      j["truth_volume_ml"] = truth_ml;
      if (!j["volume_ml"].is_null()) {
        const auto e = volume_error(j["volume_ml"].get<double>(), truth_ml);
        j["volume_error_ml"] = e.error_ml;
        j["volume_error_percent"] = e.error_percent;
      }
      per_vertex = d.vertex_distance_mm;
    }
    if (!o->distances.empty()) {
      if (per_vertex.empty())
        throw InvalidInputError("--write-distances needs --reference or --phantom");
      mesh.point_data["distance_mm"] = per_vertex;
      write_mesh(o->distances, mesh, MeshFormat::Vtp);
    }
    const std::string text = j.dump(1) + "\n";
    if (!o->out.empty()) write_file_atomically(o->out, text);
    std::cout << text;
  });
}

namespace {

// One CSV line's cells: commas split them, except inside double quotes
// ("" is a quote inside them); trailing blanks and CRs are trimmed.
std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted && ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"';
      ++i;
    } else if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += ch;
    }
  }
  for (auto& c : out)
    while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
  return out;
}

struct ColumnQuery {
  std::string x, y;
  std::vector<std::pair<std::string, std::string>> where;  // column, value: every one must hold
  bool skip_missing = false;
};

struct Columns {
  std::vector<double> x, y;
  int skipped = 0;  // rows left out for a missing value (skip_missing)
};

// Columns x and y of a CSV file with a header line, as numbers, from the
// rows that match every `where`; a row lacking x or y is an error, or left
// out and counted with skip_missing.
Columns read_columns(const std::string& file, const ColumnQuery& q) {
  std::istringstream in(read_text_file(file));
  std::string line;
  if (!std::getline(in, line)) throw InvalidInputError("'" + file + "' is empty");
  const auto header = csv_cells(line);
  auto column = [&](const std::string& name) {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return k;
    throw InvalidInputError("'" + file + "' has no column '" + name + "'");
  };
  const std::size_t cx = column(q.x), cy = column(q.y);
  std::vector<std::pair<std::size_t, std::string>> where;
  for (const auto& [name, value] : q.where) where.emplace_back(column(name), value);
  Columns out;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto cells = csv_cells(line);
    auto cell = [&](std::size_t c) { return c < cells.size() ? cells[c] : std::string(); };
    if (!std::all_of(where.begin(), where.end(),
                     [&](const auto& w) { return cell(w.first) == w.second; }))
      continue;
    if (cell(cx).empty() || cell(cy).empty()) {
      if (q.skip_missing) {
        ++out.skipped;
        continue;
      }
      throw InvalidInputError("'" + file + "' line " + std::to_string(line_no) +
                              ": missing value in column " + header[cell(cx).empty() ? cx : cy] +
                              " (--skip-missing leaves such rows out)");
    }
    auto value = [&](std::size_t c) {
      try {
        std::size_t used = 0;
        const double v = std::stod(cells[c], &used);
        if (used != cells[c].size()) throw std::invalid_argument("x");
        return v;
      } catch (const std::exception&) {
        throw InvalidInputError("'" + file + "' line " + std::to_string(line_no) + ": '" +
                                cells[c] + "' in column " + header[c] + " is not a number");
      }
    };
    out.x.push_back(value(cx));
    out.y.push_back(value(cy));
  }
  return out;
}

json agreement_json(const AgreementResult& a, const std::string& x, const std::string& y) {
  const auto& ba = a.bland_altman;
  return {{"n", a.n},
          {"x", x},
          {"y", y},
          {"mean_x", a.mean_x},
          {"sd_x", a.sd_x},
          {"mean_y", a.mean_y},
          {"sd_y", a.sd_y},
          {"pearson",
           {{"r", a.pearson.r},
            {"t", a.pearson.t},
            {"p", a.pearson.p},
            {"ci95", {a.pearson.ci_low, a.pearson.ci_high}}}},
          {"spearman_rho", a.spearman_rho},
          {"regression",
           {{"slope", a.regression.slope},
            {"intercept", a.regression.intercept},
            {"r_squared", a.regression.r_squared}}},
          {"paired_t",
           {{"mean_difference", a.paired_t.mean_difference},
            {"t", a.paired_t.t},
            {"df", a.paired_t.df},
            {"p", a.paired_t.p}}},
          {"bland_altman",
           {{"bias", ba.bias},
            {"sd", ba.sd},
            {"limits", {ba.lower_limit, ba.upper_limit}},
            {"bias_ci95", {ba.bias_ci_low, ba.bias_ci_high}},
            {"lower_limit_ci95", {ba.lower_limit_ci_low, ba.lower_limit_ci_high}},
            {"upper_limit_ci95", {ba.upper_limit_ci_low, ba.upper_limit_ci_high}},
            {"cv_percent", ba.cv_percent},
            {"within_subject_cv_percent", ba.within_subject_cv_percent},
            {"repeatability_coefficient", ba.repeatability_coefficient}}},
          {"icc",
           {{"icc_2_1", a.icc.icc_2_1},
            {"icc_2_1_ci95", {a.icc.ci_2_1_low, a.icc.ci_2_1_high}},
            {"icc_3_1", a.icc.icc_3_1},
            {"icc_3_1_ci95", {a.icc.ci_3_1_low, a.icc.ci_3_1_high}}}}};
}

void print_agreement(const AgreementResult& a, const std::string& x, const std::string& y) {
  const auto& ba = a.bland_altman;
  std::cout << std::setprecision(4);
  std::cout << "n = " << a.n << "\n"
            << x << ": mean " << a.mean_x << ", SD " << a.sd_x << "\n"
            << y << ": mean " << a.mean_y << ", SD " << a.sd_y << "\n"
            << "Pearson r = " << a.pearson.r << ", t(" << a.n - 2 << ") = " << a.pearson.t
            << ", p = " << p_text(a.pearson.p) << ", 95% CI [" << a.pearson.ci_low << ", "
            << a.pearson.ci_high << "]\n"
            << "Spearman rho = " << a.spearman_rho << "\n"
            << "Regression " << y << " = " << a.regression.slope << " * " << x
            << (a.regression.intercept < 0 ? " - " : " + ") << std::abs(a.regression.intercept)
            << ", R^2 = " << a.regression.r_squared << "\n"
            << "Paired t: mean difference " << a.paired_t.mean_difference << ", t(" << a.paired_t.df
            << ") = " << a.paired_t.t << ", p = " << p_text(a.paired_t.p) << "\n"
            << "Bland-Altman of " << x << " - " << y << ": bias " << ba.bias << " ["
            << ba.bias_ci_low << ", " << ba.bias_ci_high << "], SD " << ba.sd
            << ", limits of agreement " << ba.lower_limit << " [" << ba.lower_limit_ci_low << ", "
            << ba.lower_limit_ci_high << "] to " << ba.upper_limit << " [" << ba.upper_limit_ci_low
            << ", " << ba.upper_limit_ci_high << "]\n"
            << "Coefficient of variation SD(diff)/mean " << ba.cv_percent << " %, within-subject "
            << ba.within_subject_cv_percent << " %, repeatability coefficient "
            << ba.repeatability_coefficient << "\n"
            << "ICC(2,1) = " << a.icc.icc_2_1 << " [" << a.icc.ci_2_1_low << ", "
            << a.icc.ci_2_1_high << "], ICC(3,1) = " << a.icc.icc_3_1 << " [" << a.icc.ci_3_1_low
            << ", " << a.icc.ci_3_1_high << "]\n";
}

}  // namespace

void add_agree_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("agree", "Agreement statistics between two columns of a CSV file");
  struct Options {
    std::string file;
    ColumnQuery q;
    std::vector<std::string> where;
    bool as_json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("file", o->file, "CSV file with a header line")->required();
  cmd->add_option("--x", o->q.x,
                  "Column of the values tested, e.g. volume_ml (differences are x - y; the "
                  "regression is y on x)")
      ->required();
  cmd->add_option("--y", o->q.y, "Column they are compared with, e.g. truth_ml")->required();
  cmd->add_option("--where", o->where,
                  "Only rows where COLUMN=VALUE, e.g. method=graph-cut for a study's "
                  "results.csv (repeatable: every one must hold)");
  cmd->add_flag("--skip-missing", o->q.skip_missing,
                "Leave out rows with an empty x or y (a failed case) instead of stopping");
  cmd->add_flag("--json", o->as_json, "Print JSON instead of a table");
  cmd->callback([o] {
    for (const auto& w : o->where) {
      const auto eq = w.find('=');
      if (eq == std::string::npos || eq == 0)
        throw InvalidInputError("--where '" + w + "': expected COLUMN=VALUE");
      o->q.where.emplace_back(w.substr(0, eq), w.substr(eq + 1));
    }
    const auto [x, y, skipped] = read_columns(o->file, o->q);
    if (skipped > 0)
      std::cerr << "note: " << skipped << " row" << (skipped == 1 ? "" : "s")
                << " with a missing value left out\n";
    const auto a = agreement(x, y);
    if (o->as_json)
      std::cout << agreement_json(a, o->q.x, o->q.y).dump(1) << "\n";
    else
      print_agreement(a, o->q.x, o->q.y);
  });
}

}  // namespace rvbench::cli
