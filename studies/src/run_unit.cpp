#include "run_unit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "metrics/distance.h"
#include "metrics/mesh_io.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "recon/baselines/disc_summation.h"

namespace rvbench::studies {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Base, mid and apex: thirds of the truth surface's extent along the
// short-axis stack normal, the base third at the end the input names
// (metadata "base_end": "first" = the lowest position). Not valid when the
// input does not say which end is the base or has no short-axis slice.
struct SurfaceThirds {
  Eigen::Vector3d normal{0, 0, 1};
  double lo = 0, hi = 0;
  bool base_low = true;
  bool valid = false;
  int region_of(const Eigen::Vector3d& x) const {
    const double f = std::clamp((normal.dot(x) - lo) / (hi - lo), 0.0, 1.0);
    const int third = std::min(2, static_cast<int>(f * 3));  // 0 lowest
    return base_low ? third : 2 - third;                     // 0 base, 1 mid, 2 apex
  }
};

SurfaceThirds surface_thirds(const ContourSet& set, int frame,
                             const std::vector<Eigen::Vector3d>& truth_points) {
  SurfaceThirds t;
  const auto it = set.metadata.find("base_end");
  if (it == set.metadata.end() || (it->second != "first" && it->second != "last")) return t;
  t.base_low = it->second == "first";
  const Frame* f = nullptr;
  for (const auto& fr : set.frames)
    if (fr.index == frame) f = &fr;
  if (!f) return t;
  for (const auto& s : f->slices)
    if (s.view == SliceView::ShortAxis && !s.contours.empty()) {
      t.normal = s.geometry.normal();
      t.valid = true;
      break;
    }
  if (!t.valid || truth_points.empty()) return t;
  t.lo = t.hi = t.normal.dot(truth_points.front());
  for (const auto& p : truth_points) {
    t.lo = std::min(t.lo, t.normal.dot(p));
    t.hi = std::max(t.hi, t.normal.dot(p));
  }
  t.valid = t.hi > t.lo;
  return t;
}

// What the unit's cases are measured against.
struct UnitTruth {
  std::optional<double> volume_ml;         // phantoms: the frame's exact volume
  std::unique_ptr<phantoms::Shape> shape;  // where surface distances are measured
  bool complete = true;                    // the frame lacks no slice its neighbours have
};

UnitTruth unit_truth(const Study& study, const Unit& u, const SeriesCache::Entry& e) {
  UnitTruth t;
  if (e.truth) {
    t.volume_ml = 0;
    for (const auto& f : e.truth->frames)
      if (f.index == u.frame) t.volume_ml = f.volume_ml;
    const bool ed_es = u.frame == e.truth->ed_frame || u.frame == e.truth->es_frame;
    if (study.surface_frames == SurfaceFrames::All ||
        (study.surface_frames == SurfaceFrames::EdEs && ed_es))
      t.shape = e.truth->frame_shape(u.frame, *e.ed_shape);
  }
  const auto lacking = recon::incomplete_frames(e.contours);
  t.complete = std::find(lacking.begin(), lacking.end(), u.frame) == lacking.end();
  return t;
}

MeshMeasures measure_mesh(const TriangleMesh& mesh, const MeshValidity& validity) {
  MeshMeasures m;
  m.valid = validity.valid();
  if (!m.valid) m.defects = validity.summary();
  // A ventricle is a topological sphere: a handle (genus > 0) is a topology
  // error that volume and distance barely show.
  m.genus = validity.genus;
  m.triangles = mesh.triangles.size();
  MeshQualityParams qp;
  qp.all_measures = false;  // the study records only angle and radius-ratio figures
  const auto q = mesh_quality(mesh, qp);
  m.share_min_angle_30 = q.share_min_angle_30;
  m.min_angle_deg = q.summary.at("min_angle_deg").min;
  m.angle_histogram_5deg = q.angle_histogram.counts;
  m.radius_ratio_histogram = q.radius_ratio_histogram.counts;
  return m;
}

SurfaceDistanceResult measure_surface(const Study& study, const Unit& u,
                                      const SeriesCache::Entry& e, const phantoms::Shape& shape,
                                      const TriangleMesh& mesh) {
  constexpr double edge = 1.0;
  const auto samples = shape.surface_samples(edge);
  SurfaceDistanceParams sp;
  sp.sample_spacing_mm = study.surface_sample_spacing_mm;
  const SurfaceThirds thirds = surface_thirds(e.contours, u.frame, samples);
  if (thirds.valid) {
    sp.region_count = 3;
    sp.region_of = [&thirds](const Eigen::Vector3d& x) { return thirds.region_of(x); };
  }
  const auto d = surface_distance_to_truth(
      mesh,
      [&](const Eigen::Vector3d& x) { return shape.closest_surface_point(x).signed_distance_mm; },
      shape.distance_bound_mm(), samples, edge * std::sqrt(3.0), sp);
  SurfaceDistanceResult s{d.hausdorff_mm, d.mean_mm, d.p95_mm, d.bound_mm, std::nullopt};
  if (thirds.valid) {  // where on the surface the error falls
    s.regions.emplace();
    for (std::size_t k = 0; k < 3; ++k)
      (*s.regions)[k] = {d.regions[k].mean_mm, d.regions[k].p95_mm, d.regions[k].max_mm,
                         d.regions[k].samples};
  }
  return s;
}

// Any method's output measured alike: what it returned, its mesh's quality
// and validity, its surface's distance to the truth and its volume's error.
void measure_case(const Study& study, const Unit& u, const SeriesCache::Entry& e,
                  const UnitTruth& truth, MethodOutput out, CaseResult& c) {
  c.volume_ml = out.volume_ml;
  c.contoured_slices = out.contoured_slices;
  c.volume_cut_ml = out.volume_cut_ml;
  c.volume_smoothed_ml = out.volume_smoothed_ml;
  c.warnings = std::move(out.warnings);
  c.stage_ms = out.stage_ms;
  c.command_ms = out.command_ms;
  if (out.mesh) {
    const MeshValidity validity = out.validity ? *out.validity : check_validity(*out.mesh);
    c.mesh = measure_mesh(*out.mesh, validity);
    if (truth.shape) c.surface = measure_surface(study, u, e, *truth.shape, *out.mesh);
  }
  if (truth.volume_ml) {
    const double t = *truth.volume_ml;
    c.truth = TruthComparison{t, out.volume_ml - t, 100 * (out.volume_ml - t) / t};
  }
}

// One method on the unit's frame: dispatch to its backend, then measure.
CaseResult run_case(const Study& study, const Unit& u, const SeriesCache::Entry& e,
                    const UnitTruth& truth, const Method& m, const fs::path& work_dir,
                    const fs::path& mesh_dir) {
  CaseResult c;
  c.subject = u.subject;
  c.variant = u.variant;
  c.frame = u.frame;
  c.method = m.name;
  c.key = u.key() + "/" + m.name;
  const auto t0 = Clock::now();
  try {
    MethodOutput out = m.backend->run(MethodCase{e.contours, u.frame, work_dir / m.name});
    c.method_ms = ms_since(t0);  // the method's own time, without the measurements
    if (!mesh_dir.empty() && out.mesh) {
      std::string name = c.key;
      std::replace(name.begin(), name.end(), '/', '_');
      fs::create_directories(mesh_dir);
      write_mesh(mesh_dir / (name + ".vtp"), *out.mesh);
    }
    measure_case(study, u, e, truth, std::move(out), c);
  } catch (const MethodError& ex) {
    c.status = CaseStatus::Failed;
    c.error = ex.what();
    c.failure_reason = ex.reason;
    c.stderr_tail = ex.stderr_tail;
    c.command_ms = ex.command_ms;
  } catch (const std::exception& ex) {
    c.status = CaseStatus::Failed;
    c.error = ex.what();
  }
  c.complete = truth.complete;
  c.time_ms = ms_since(t0);
  return c;
}

}  // namespace

std::vector<CaseResult> run_unit(const Study& study, const Unit& u, const SeriesCache::Entry& e,
                                 const fs::path& work_dir, const fs::path& mesh_dir,
                                 const std::set<std::string>& only) {
  const UnitTruth truth = unit_truth(study, u, e);
  std::vector<CaseResult> out;
  for (const auto& m : study.methods)
    if (only.empty() || only.count(m.name))
      out.push_back(run_case(study, u, e, truth, m, work_dir, mesh_dir));
  return out;
}

}  // namespace rvbench::studies
