// The low-angle cleanup after remeshing (recon/src/surface/low_angle_cleanup.h): a
// sphere mesh with one needle, one cap or one valence-3 fan made by hand
// comes back without triangles below 10 degrees, valid, and on the sphere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "mesh_checks.h"
#include "metrics/quality.h"
#include "metrics/validity.h"
#include "metrics/volume.h"
#include "phantoms/phantom.h"
#include "recon/contours/contour_io.h"
#include "recon/reconstruct.h"
#include "rvbench/errors.h"
#include "sphere_mesh.h"
#include "studies/study.h"
#include "surface/low_angle_cleanup.h"
#include "test_paths.h"

using namespace rvbench;
using namespace rvbench::recon;
using Eigen::Vector3d;

namespace {
constexpr double kRadius = 20;

Vector3d onto_sphere(const Vector3d& x) { return kRadius * x.normalized(); }

// An icosahedron subdivided three times onto the sphere: 1280 faces, edges
// 2.7-3.5 mm, smallest angle above 50 degrees.
TriangleMesh sphere() { return test_support::icosphere(kRadius, 3); }

// A vertex of triangle 0 moved 90 % of the way to its neighbour: needles.
TriangleMesh with_needle() {
  TriangleMesh m = sphere();
  const auto t = m.triangles[0];
  auto& a = m.vertices[static_cast<std::size_t>(t[0])];
  a = onto_sphere(a + 0.9 * (m.vertices[static_cast<std::size_t>(t[1])] - a));
  return m;
}

// The corner of triangle 0 opposite its first edge moved to 5 % of its
// height above that edge: an angle near 170 degrees.
TriangleMesh with_cap() {
  TriangleMesh m = sphere();
  const auto t = m.triangles[0];
  const Vector3d mid = 0.5 * (m.vertices[static_cast<std::size_t>(t[0])] +
                              m.vertices[static_cast<std::size_t>(t[1])]);
  auto& c = m.vertices[static_cast<std::size_t>(t[2])];
  c = onto_sphere(mid + 0.05 * (c - mid));
  return m;
}

// Triangle 0 split at a point close to its first edge: a valence-3 vertex.
TriangleMesh with_valence3() {
  TriangleMesh m = sphere();
  const auto t = m.triangles[0];
  const Vector3d mid = 0.5 * (m.vertices[static_cast<std::size_t>(t[0])] +
                              m.vertices[static_cast<std::size_t>(t[1])]);
  const int p = static_cast<int>(m.vertices.size());
  m.vertices.push_back(onto_sphere(0.95 * mid + 0.05 * m.vertices[static_cast<std::size_t>(t[2])]));
  m.triangles[0] = {t[0], t[1], p};
  m.triangles.push_back({t[1], t[2], p});
  m.triangles.push_back({t[2], t[0], p});
  return m;
}

// The first run's limits only: for tests of those limits.
void no_retries(LowAngleCleanupParams& p) {
  p.retry_normal_change_deg = {};
  p.retry_spike_volume_mm3 = 0;
  p.retry_surface_offset_mm = 0;
}

void expect_cleaned(const TriangleMesh& in, const char* what) {
  SCOPED_TRACE(what);
  const MeshValidity v = check_validity(in);
  ASSERT_TRUE(v.valid()) << v.summary();
  ASSERT_GT(mesh_quality(in).count_min_angle_below_10, 0);  // the defect is there
  const LowAngleCleanupResult r = improve_low_angle_triangles(in, v);
  EXPECT_FALSE(r.stats.reverted);
  EXPECT_GT(r.stats.below_before, 0);
  EXPECT_EQ(r.stats.below_after, 0);
  EXPECT_EQ(mesh_quality(r.mesh).count_min_angle_below_10, 0);
  EXPECT_GT(r.stats.flips + r.stats.collapses + r.stats.vertex_removals + r.stats.moves, 0);
  // The cleanup's own check agrees with a full one.
  const MeshValidity full = check_validity(r.mesh);
  EXPECT_TRUE(full.valid()) << full.summary();
  EXPECT_TRUE(r.validity.valid());
  EXPECT_EQ(full.genus, 0);
  // On the surface: every vertex within max_surface_offset_mm (0.25) of the
  // input faces, which lie within the chord depth of 3.5 mm edges on a 20 mm
  // sphere (3.5^2 / (8 * 20) = 0.077 mm) inside it.
  for (const auto& x : r.mesh.vertices) EXPECT_LE(std::abs(x.norm() - kRadius), 0.25 + 0.077);
  EXPECT_NEAR(mesh_volume_ml(r.mesh), mesh_volume_ml(in), 1e-3 * mesh_volume_ml(in));
}
}  // namespace

TEST(LowAngleCleanup, SphereMeshHasNoLowAngleTriangles) {
  const TriangleMesh m = sphere();
  ASSERT_TRUE(check_validity(m).valid());
  EXPECT_EQ(mesh_quality(m).count_min_angle_below_10, 0);
  // Nothing to do: the mesh comes back as it was.
  const LowAngleCleanupResult r = improve_low_angle_triangles(m, check_validity(m));
  EXPECT_EQ(r.stats.below_before, 0);
  EXPECT_EQ(r.stats.attempts, 0);
  EXPECT_EQ(r.mesh.vertices, m.vertices);
  EXPECT_EQ(r.mesh.triangles, m.triangles);
}

TEST(LowAngleCleanup, RemovesNeedleCapAndValence3Fan) {
  expect_cleaned(with_needle(), "needle");
  expect_cleaned(with_cap(), "cap");
  expect_cleaned(with_valence3(), "valence-3 fan");
}

TEST(LowAngleCleanup, IsDeterministic) {
  const TriangleMesh in = with_needle();
  const auto a = improve_low_angle_triangles(in, check_validity(in));
  const auto b = improve_low_angle_triangles(in, check_validity(in));
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
}

TEST(LowAngleCleanup, RejectsInvalidInputAndParameters) {
  const TriangleMesh in = with_needle();
  const MeshValidity v = check_validity(in);
  TriangleMesh open = in;
  open.triangles.pop_back();
  EXPECT_THROW(improve_low_angle_triangles(open, check_validity(open)), InvalidInputError);
  LowAngleCleanupParams p;
  p.min_angle_deg = 0;
  EXPECT_THROW(improve_low_angle_triangles(in, v, p), InvalidInputError);
  p = {};
  p.max_normal_change_deg = 120;
  EXPECT_THROW(improve_low_angle_triangles(in, v, p), InvalidInputError);
  p = {};
  p.max_surface_offset_mm = -1;
  EXPECT_THROW(improve_low_angle_triangles(in, v, p), InvalidInputError);
  // The retries' limits: a normal change of at most 90 degrees, a volume
  // of at least 0 (limits not wider than the first run's skip the retry).
  for (double second : {95.0, -1.0}) {
    p = {};
    p.retry_normal_change_deg = {45, second};
    EXPECT_THROW(improve_low_angle_triangles(in, v, p), InvalidInputError) << second;
  }
  p = {};
  p.retry_spike_volume_mm3 = -1;
  EXPECT_THROW(improve_low_angle_triangles(in, v, p), InvalidInputError);
  p = {};
  p.retry_surface_offset_mm = -1;
  EXPECT_THROW(improve_low_angle_triangles(in, v, p), InvalidInputError);
  p = {};
  p.retry_normal_change_deg = {};  // off
  p.retry_spike_volume_mm3 = 0;
  p.retry_surface_offset_mm = 0;
  EXPECT_NO_THROW(improve_low_angle_triangles(in, v, p));
  p = {};
  p.max_normal_change_deg = 60;  // wider than the retries' 45 and 60: they are skipped, no error
  EXPECT_NO_THROW(improve_low_angle_triangles(in, v, p));
}

TEST(LowAngleCleanup, ValidityAfterEditFindsAnIntersectionItWasToldAbout) {
  // The local check must see an intersection that involves a changed face.
  TriangleMesh m = sphere();
  const auto t = m.triangles[0];
  // Push a corner of face 0 through the sphere to the far side.
  m.vertices[static_cast<std::size_t>(t[0])] *= -1.05;
  std::vector<int> changed;
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int c : m.triangles[f])
      if (c == t[0]) changed.push_back(static_cast<int>(f));
  const MeshValidity local = check_validity_after_edit(m, changed);
  const MeshValidity full = check_validity(m);
  ASSERT_GT(full.self_intersecting_pairs, 0);
  EXPECT_EQ(local.self_intersecting_pairs, full.self_intersecting_pairs);
  EXPECT_THROW(check_validity_after_edit(m, {static_cast<int>(m.triangles.size())}),
               InvalidInputError);
}

TEST(LowAngleCleanup, ReconstructionOfCrescentHasFewerLowAngleTriangles) {
  // The gate's crescent at ED, interpolated with the arc-length
  // correspondence: the remeshed surface keeps 4 triangles below 10 degrees
  // (thin wedges, the apical tip); the cleanup leaves at most 2 and the
  // result stays valid. With matched normals (the default), or with the
  // valve plane followed across its gaps (points.cut_planes, on by
  // default), this frame has none to clean up.
  phantoms::PhantomSpec spec;
  spec.family = "crescent-rv";
  spec.motion.frames = 10;
  const auto series =
      phantoms::generate_series(spec, phantoms::Subject{"s", 'F', 30, 1.6, 900, 150, 60});
  ReconParams arc;
  arc.points.correspondence = CorrespondenceMethod::ArcLength;
  arc.points.cut_planes.enabled = false;
  const FrameReconstruction r = reconstruct_frame(series.contours, 0, arc);
  ASSERT_EQ(r.groups.size(), 1u);
  const auto& g = r.groups[0];
  EXPECT_TRUE(test_support::is_closed_sphere(r.mesh));
  ASSERT_GT(g.low_angle.below_before, 0);
  EXPECT_LT(g.low_angle.below_after, g.low_angle.below_before);
  EXPECT_EQ(mesh_quality(r.mesh).count_min_angle_below_10, g.low_angle.below_after);
  ReconParams off = arc;
  off.low_angle.enabled = false;
  const FrameReconstruction r0 = reconstruct_frame(series.contours, 0, off);
  EXPECT_EQ(r0.groups[0].low_angle.below_before, 0);
  EXPECT_EQ(mesh_quality(r0.mesh).count_min_angle_below_10, g.low_angle.below_before);
}

// Paper cohort subject 7, frame 8, interpolated without its valve plane
// (points.cut_planes off; with it the frame's surface has none left after
// the first run): the remeshed surface has 4 triangles below 10 degrees at
// sharp creases (dihedral angles of 90-140 degrees across their edges).
// With the 25 degree normal limit every
// edit left for two of them turns a face too far; the second run with 45
// degrees, from the first run's result, removes them, and the surface stays
// valid and in place.
TEST(LowAngleCleanup, SecondRunWithAWiderNormalLimitClearsSharpCreases) {
  const auto study = studies::read_study(test_paths::source_dir() + "/studies/paper-cohort.json");
  ASSERT_GE(study.subjects.size(), 7u);
  const auto series = phantoms::generate_series(study.variants.at(0).spec, study.subjects[6], 6);
  ReconParams raw;
  raw.low_angle.enabled = false;
  raw.points.cut_planes.enabled = false;
  const FrameReconstruction fr = reconstruct_frame(series.contours, 8, raw);
  ASSERT_TRUE(test_support::is_closed_sphere(fr.mesh)) << fr.validity.summary();
  const int before = mesh_quality(fr.mesh).count_min_angle_below_10;
  ASSERT_GT(before, 0);
  LowAngleCleanupParams one;
  no_retries(one);
  const LowAngleCleanupResult first = improve_low_angle_triangles(fr.mesh, fr.validity, one);
  ASSERT_GT(first.stats.below_after, 0)
      << "the first run alone clears this frame: the test checks nothing";
  EXPECT_EQ(first.stats.retries_kept, 0);
  const LowAngleCleanupResult both = improve_low_angle_triangles(fr.mesh, fr.validity);
  EXPECT_GE(both.stats.retries_kept, 1);
  EXPECT_EQ(both.stats.below_before, before);
  EXPECT_LT(both.stats.below_after, first.stats.below_after);
  EXPECT_EQ(mesh_quality(both.mesh).count_min_angle_below_10, both.stats.below_after);
  const MeshValidity v = check_validity(both.mesh);
  EXPECT_TRUE(v.valid()) << v.summary();
  EXPECT_EQ(v.genus, fr.validity.genus);
  // A few local edits, each moving the surface by at most 0.25 mm over a
  // few mm^2: the volume stays within 0.01 mL.
  EXPECT_NEAR(mesh_volume_ml(both.mesh), mesh_volume_ml(fr.mesh), 0.01);
  // The counts add up over the two runs.
  EXPECT_GE(both.stats.flips + both.stats.collapses + both.stats.vertex_removals +
                both.stats.moves + both.stats.tips_excised,
            first.stats.flips + first.stats.collapses + first.stats.vertex_removals +
                first.stats.moves + first.stats.tips_excised);
}

namespace {
// Face 0 with a needle on it: a copy of the face shrunk to 10 % about its
// centroid (edges about 0.3 mm) carries a valence-3 tip 3 mm out along the
// normal; a ring of six faces joins it to the rest. The tip's corner angles
// sum to about 17 degrees and it cuts off a tetrahedron of about 0.04 mm^3,
// like the apical spikes of the paper cohort.
struct Spiked {
  TriangleMesh mesh;
  int tip = -1;
  double spike_volume_mm3 = 0;
};
Spiked with_spike(double shrink = 0.1, double height_mm = 3.0) {
  Spiked s;
  TriangleMesh m = sphere();
  const auto t = m.triangles[0];
  std::array<Vector3d, 3> c;
  for (int k = 0; k < 3; ++k)
    c[static_cast<std::size_t>(k)] =
        m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
  const Vector3d centroid = (c[0] + c[1] + c[2]) / 3;
  std::array<int, 3> in{};
  for (int k = 0; k < 3; ++k) {
    in[static_cast<std::size_t>(k)] = static_cast<int>(m.vertices.size());
    m.vertices.push_back(
        onto_sphere(centroid + shrink * (c[static_cast<std::size_t>(k)] - centroid)));
  }
  s.tip = static_cast<int>(m.vertices.size());
  m.vertices.push_back(onto_sphere(centroid) + height_mm * centroid.normalized());
  std::vector<std::array<int, 3>> faces;
  for (int k = 0; k < 3; ++k)
    faces.push_back(
        {in[static_cast<std::size_t>(k)], in[static_cast<std::size_t>((k + 1) % 3)], s.tip});
  for (int k = 0; k < 3; ++k) {
    const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
    const int pa = in[static_cast<std::size_t>(k)], pb = in[static_cast<std::size_t>((k + 1) % 3)];
    faces.push_back({a, b, pb});
    faces.push_back({a, pb, pa});
  }
  for (std::size_t f = 1; f < m.triangles.size(); ++f) faces.push_back(m.triangles[f]);
  m.triangles = std::move(faces);
  const Vector3d& A = m.vertices[static_cast<std::size_t>(in[0])];
  const Vector3d& B = m.vertices[static_cast<std::size_t>(in[1])];
  const Vector3d& C = m.vertices[static_cast<std::size_t>(in[2])];
  s.spike_volume_mm3 =
      std::abs((m.vertices[static_cast<std::size_t>(s.tip)] - A).dot((B - A).cross(C - A))) / 6;
  s.mesh = std::move(m);
  return s;
}

bool has_vertex_near(const TriangleMesh& m, const Vector3d& x) {
  for (const auto& v : m.vertices)
    if ((v - x).norm() < 1e-9) return true;
  return false;
}
}  // namespace

// A valence-3 needle 8 mm long on a base about 1.2 mm wide (the base copy
// of face 0 shrunk to 41 %), whose tetrahedron lies between
// max_spike_volume_mm3 (1 mm^3) and the last retry's limit (3 mm^3): the
// first two runs leave its triangles below 10 degrees, and the last retry
// removes it. Such a needle (8 mm long, 1.4 mm wide, about 2.3 mm^3) was
// left on the real dense case's frame 2 under the fill-first manifold
// repair; no frame of the real cases or of five paper-cohort subjects needs
// the last retry with the blunt rule that weighs filling against emptying.
TEST(LowAngleCleanup, LastRetryRemovesALongNeedle) {
  const Spiked s = with_spike(0.41, 8.0);
  const MeshValidity v = check_validity(s.mesh);
  ASSERT_TRUE(v.valid()) << v.summary();
  const LowAngleCleanupParams defaults;
  ASSERT_GT(s.spike_volume_mm3, defaults.max_spike_volume_mm3);
  ASSERT_LT(s.spike_volume_mm3, defaults.retry_spike_volume_mm3);
  LowAngleCleanupParams two;
  two.retry_spike_volume_mm3 = 0;
  two.retry_surface_offset_mm = 0;
  const LowAngleCleanupResult before = improve_low_angle_triangles(s.mesh, v, two);
  ASSERT_GT(before.stats.below_after, 0)
      << "nothing left for the last retry: the test checks nothing";
  const LowAngleCleanupResult all = improve_low_angle_triangles(s.mesh, v);
  EXPECT_EQ(all.stats.below_after, 0);
  EXPECT_GT(all.stats.spikes_removed + all.stats.tips_excised,
            before.stats.spikes_removed + before.stats.tips_excised);
  EXPECT_FALSE(has_vertex_near(all.mesh, s.mesh.vertices[static_cast<std::size_t>(s.tip)]));
  EXPECT_EQ(mesh_quality(all.mesh).count_min_angle_below_10, all.stats.below_after);
  const MeshValidity after = check_validity(all.mesh);
  EXPECT_TRUE(after.valid()) << after.summary();
  // The volume falls by the tetrahedron cut off, and by the few other edits
  // within the 0.5 mm offset of the last retry near the ring (a small part
  // of a mm^3).
  const double removed_mm3 = 1000 * (mesh_volume_ml(before.mesh) - mesh_volume_ml(all.mesh));
  EXPECT_GT(removed_mm3, 0.5 * s.spike_volume_mm3);
  EXPECT_LT(removed_mm3, s.spike_volume_mm3 + 0.5);
}

TEST(LowAngleCleanup, RemovesASpikeTipWhateverItsHeight) {
  const Spiked s = with_spike();
  const MeshValidity v = check_validity(s.mesh);
  ASSERT_TRUE(v.valid()) << v.summary();
  ASSERT_LT(s.spike_volume_mm3, 0.1);
  const Vector3d tip = s.mesh.vertices[static_cast<std::size_t>(s.tip)];
  // The tip stands 3 mm off its base: far beyond max_surface_offset_mm
  // (0.25), so only the spike rule may remove it.
  const LowAngleCleanupResult r = improve_low_angle_triangles(s.mesh, v);
  EXPECT_EQ(r.stats.spikes_removed, 1);
  EXPECT_FALSE(has_vertex_near(r.mesh, tip));
  EXPECT_TRUE(check_validity(r.mesh).valid()) << check_validity(r.mesh).summary();
  // The volume falls by the tetrahedron cut off, and by the few other edits
  // within max_surface_offset_mm of the ring (a small part of a mm^3).
  const double removed_mm3 = 1000 * (mesh_volume_ml(s.mesh) - mesh_volume_ml(r.mesh));
  EXPECT_GT(removed_mm3, 0.5 * s.spike_volume_mm3);
  EXPECT_LT(removed_mm3, s.spike_volume_mm3 + 0.5);
  for (const auto& x : r.mesh.vertices) EXPECT_LE(std::abs(x.norm() - kRadius), 0.25 + 0.077);

  // Turned off (with the tip excision, which would cut it off as a 3-face
  // tip), or with a volume limit below the spike's: the tip stays.
  LowAngleCleanupParams off;
  off.spike_angle_sum_deg = 0;
  off.max_tip_faces = 0;
  const LowAngleCleanupResult kept = improve_low_angle_triangles(s.mesh, v, off);
  EXPECT_EQ(kept.stats.spikes_removed, 0);
  EXPECT_TRUE(has_vertex_near(kept.mesh, tip));
  LowAngleCleanupParams small;
  small.max_spike_volume_mm3 = 0.5 * s.spike_volume_mm3;
  no_retries(small);  // the retries' wider limits would take it
  EXPECT_TRUE(has_vertex_near(improve_low_angle_triangles(s.mesh, v, small).mesh, tip));
  LowAngleCleanupParams bad;
  bad.spike_angle_sum_deg = 400;
  EXPECT_THROW(improve_low_angle_triangles(s.mesh, v, bad), InvalidInputError);
}

namespace {
// Face 0 carries a thin prism: its base, a copy of the face shrunk to 10 %
// about its centroid (edges about 0.3 mm), is a 3-cycle of edges with no
// face on it; a second ring 2 mm out and a valence-3 apex 4 mm out close
// it. The 9 faces behind the base cycle are slivers (about 8 degrees) that
// no flip (their edges exist), collapse (the link condition) or spike
// removal (the ring's vertices have valence 4) can touch: the tip excision
// must. With `needle`, base corner 1 sits 0.02 mm from corner 0, so the
// base face that replaces the tip is itself a needle and has to go with
// the collapse of its short edge.
struct Prism {
  TriangleMesh mesh;
  std::vector<Vector3d> tip_points;  // the ring and the apex
  double volume_mm3 = 0;             // of the prism and apex beyond the base
};
Prism with_prism(bool needle) {
  Prism s;
  TriangleMesh m = sphere();
  const auto t = m.triangles[0];
  std::array<Vector3d, 3> c;
  for (std::size_t k = 0; k < 3; ++k) c[k] = m.vertices[static_cast<std::size_t>(t[k])];
  const Vector3d centroid = (c[0] + c[1] + c[2]) / 3, up = centroid.normalized();
  std::array<Vector3d, 3> base;
  for (std::size_t k = 0; k < 3; ++k) base[k] = onto_sphere(centroid + 0.1 * (c[k] - centroid));
  if (needle) base[1] = base[0] + 0.02 * (base[1] - base[0]).normalized();
  std::array<int, 3> in{}, mid{};
  for (std::size_t k = 0; k < 3; ++k) {
    in[k] = static_cast<int>(m.vertices.size());
    m.vertices.push_back(base[k]);
  }
  for (std::size_t k = 0; k < 3; ++k) {
    mid[k] = static_cast<int>(m.vertices.size());
    m.vertices.push_back(base[k] + 2.0 * up);
    s.tip_points.push_back(m.vertices.back());
  }
  const int apex = static_cast<int>(m.vertices.size());
  m.vertices.push_back(onto_sphere(centroid) + 4.0 * up);
  s.tip_points.push_back(m.vertices.back());
  std::vector<std::array<int, 3>> faces;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t n = (k + 1) % 3;
    faces.push_back({mid[k], mid[n], apex});  // cap
    faces.push_back({in[k], in[n], mid[n]});  // prism walls
    faces.push_back({in[k], mid[n], mid[k]});
    faces.push_back({t[k], t[n], in[n]});  // ring to the rest
    faces.push_back({t[k], in[n], in[k]});
  }
  for (std::size_t f = 1; f < m.triangles.size(); ++f) faces.push_back(m.triangles[f]);
  m.triangles = std::move(faces);
  // Beyond the base: the prism (base area x 2 mm, walls straight up) and
  // the pyramid on it (the base corners lie on the sphere, within 1e-4 mm
  // of the base plane).
  const double base_area = 0.5 * (base[1] - base[0]).cross(base[2] - base[0]).norm();
  const double cap_height = (onto_sphere(centroid) + 4.0 * up - (base[0] + 2.0 * up)).dot(up);
  s.volume_mm3 = base_area * 2.0 + base_area * cap_height / 3;
  s.mesh = std::move(m);
  return s;
}
}  // namespace

TEST(LowAngleCleanup, ExcisesAThinTipBehindAThreeCycle) {
  const Prism s = with_prism(false);
  const MeshValidity v = check_validity(s.mesh);
  ASSERT_TRUE(v.valid()) << v.summary();
  ASSERT_GE(mesh_quality(s.mesh).count_min_angle_below_10, 9);  // and a few of the ring faces
  ASSERT_LT(s.volume_mm3, 0.2);
  // Without the spike rule, so that nothing else can start on the tip.
  LowAngleCleanupParams p;
  p.spike_angle_sum_deg = 0;
  const LowAngleCleanupResult r = improve_low_angle_triangles(s.mesh, v, p);
  // The apex's 3 faces behind the second ring first, then the 7 left
  // behind the base; or all 9 at once.
  EXPECT_GE(r.stats.tips_excised, 1);
  EXPECT_LE(r.stats.tips_excised, 2);
  EXPECT_EQ(r.stats.below_after, 0);
  EXPECT_EQ(mesh_quality(r.mesh).count_min_angle_below_10, 0);
  for (const Vector3d& x : s.tip_points) EXPECT_FALSE(has_vertex_near(r.mesh, x));
  const MeshValidity full = check_validity(r.mesh);
  EXPECT_TRUE(full.valid()) << full.summary();
  EXPECT_EQ(full.genus, 0);
  // The prism is what goes; other edits stay within max_surface_offset_mm.
  const double removed_mm3 = 1000 * (mesh_volume_ml(s.mesh) - mesh_volume_ml(r.mesh));
  EXPECT_NEAR(removed_mm3, s.volume_mm3, 0.05);
  for (const auto& x : r.mesh.vertices) EXPECT_LE(std::abs(x.norm() - kRadius), 0.25 + 0.077);

  // Off, or tips larger than allowed (6: the apex's 3 faces may go, the 7
  // behind the base then may not), or more volume than allowed (0.01 mm^3,
  // less than the apex's pyramid): the second ring stays.
  for (auto change : {+[](LowAngleCleanupParams& q) { q.max_tip_faces = 0; },
                      +[](LowAngleCleanupParams& q) { q.max_tip_faces = 6; },
                      +[](LowAngleCleanupParams& q) { q.max_spike_volume_mm3 = 0.01; }}) {
    LowAngleCleanupParams q = p;
    change(q);
    no_retries(q);  // the retries' wider limits would take it
    const LowAngleCleanupResult k = improve_low_angle_triangles(s.mesh, v, q);
    EXPECT_LE(k.stats.tips_excised, 1);
    EXPECT_TRUE(has_vertex_near(k.mesh, s.tip_points[0]));
    EXPECT_TRUE(check_validity(k.mesh).valid());
  }
  LowAngleCleanupParams off = p;
  off.max_tip_faces = 0;
  EXPECT_EQ(improve_low_angle_triangles(s.mesh, v, off).stats.tips_excised, 0);
  LowAngleCleanupParams bad;
  bad.max_tip_faces = -1;
  EXPECT_THROW(improve_low_angle_triangles(s.mesh, v, bad), InvalidInputError);
}

TEST(LowAngleCleanup, ExcisesATipAndCollapsesTheNeedleItLeaves) {
  const Prism s = with_prism(true);
  const MeshValidity v = check_validity(s.mesh);
  ASSERT_TRUE(v.valid()) << v.summary();
  LowAngleCleanupParams p;
  p.spike_angle_sum_deg = 0;
  const LowAngleCleanupResult r = improve_low_angle_triangles(s.mesh, v, p);
  EXPECT_GE(r.stats.tips_excised, 1);
  EXPECT_GE(r.stats.collapses, 1);
  EXPECT_EQ(r.stats.below_after, 0);
  for (const Vector3d& x : s.tip_points) EXPECT_FALSE(has_vertex_near(r.mesh, x));
  const MeshValidity full = check_validity(r.mesh);
  EXPECT_TRUE(full.valid()) << full.summary();
  EXPECT_EQ(full.genus, 0);
  for (const auto& x : r.mesh.vertices) EXPECT_LE(std::abs(x.norm() - kRadius), 0.25 + 0.077);
}

// A cap (159.7 degrees at one corner, 9.5 at another) whose obtuse corner
// sits on a ridge folded by 159 degrees, on the sensitivity study's
// crescent with 3 mm breath-hold shifts (subject-01, ES frame 8, default
// parameters): every flip, collapse and removal there turns a face across
// the ridge by more than 90 degrees, and the tangential move goes toward
// neighbours across the ridge: without the last run (cap_push_retry) the
// cleanup leaves it (smallest angle 9.52 degrees, the only triangle below
// 10 in the study's rows of default parameters without it). That run
// moves the corner away from the opposite edge within the cap's plane.
TEST(LowAngleCleanup, CapOnASharpRidgeIsPushedOpen) {
  const auto study = studies::read_study(test_paths::source_dir() + "/studies/sensitivity.json");
  const auto variant =
      std::find_if(study.variants.begin(), study.variants.end(),
                   [](const studies::Variant& v) { return v.name == "shift-3mm"; });
  ASSERT_NE(variant, study.variants.end());
  ASSERT_FALSE(study.subjects.empty());
  const auto series = phantoms::generate_series(variant->spec, study.subjects[0], 0);
  ReconParams raw;
  raw.low_angle.enabled = false;
  const FrameReconstruction fr = reconstruct_frame(series.contours, 8, raw);
  ASSERT_TRUE(test_support::is_closed_sphere(fr.mesh)) << fr.validity.summary();
  ASSERT_GT(mesh_quality(fr.mesh).count_min_angle_below_10, 0);
  LowAngleCleanupParams no_push;
  no_push.cap_push_retry = false;
  const LowAngleCleanupResult without = improve_low_angle_triangles(fr.mesh, fr.validity, no_push);
  ASSERT_GT(without.stats.below_after, 0)
      << "the other edits clear this frame: the test checks nothing";
  const LowAngleCleanupResult r = improve_low_angle_triangles(fr.mesh, fr.validity);
  EXPECT_FALSE(r.stats.reverted);
  EXPECT_EQ(r.stats.below_after, 0);
  EXPECT_EQ(r.stats.retries_kept, without.stats.retries_kept + 1);
  EXPECT_GT(r.stats.moves, without.stats.moves);
  const auto q = mesh_quality(r.mesh);
  EXPECT_EQ(q.count_min_angle_below_10, 0);
  const MeshValidity v = check_validity(r.mesh);
  EXPECT_TRUE(v.valid()) << v.summary();
  EXPECT_EQ(v.genus, fr.validity.genus);
  // Local edits of at most 0.5 mm (the widest retry's offset) over a few
  // mm^2: the volume stays within 0.01 mL.
  EXPECT_NEAR(mesh_volume_ml(r.mesh), mesh_volume_ml(fr.mesh), 0.01);
  // The same through reconstruct_frame, as the study runs it.
  const FrameReconstruction full = reconstruct_frame(series.contours, 8);
  EXPECT_EQ(mesh_quality(full.mesh).count_min_angle_below_10, 0);
  EXPECT_EQ(full.groups.at(0).low_angle.below_after, 0);
}
