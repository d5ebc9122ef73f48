// CGAL Polygon Mesh Processing: isotropic remeshing and boolean union.
#include "surface/remeshing.h"

#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/tangential_relaxation.h>

#include <boost/property_map/function_property_map.hpp>

#include "cgal_surface_mesh.h"
#include "rvbench/errors.h"

namespace rvbench::recon {
namespace PMP = CGAL::Polygon_mesh_processing;

using detail::from_surface_mesh;
using detail::to_surface_mesh;
using Mesh = detail::SurfaceMesh;

TriangleMesh isotropic_remesh(const TriangleMesh& mesh, const RemeshParams& p,
                              const std::vector<FaceRemesh>& kept, double kept_target_mm,
                              std::vector<std::uint8_t>* from_kept) {
  if (from_kept) from_kept->clear();
  if (mesh.empty()) throw InvalidInputError("remeshing: empty mesh");
  validate(p);
  if (!kept.empty() && kept.size() != mesh.triangles.size())
    throw InvalidInputError("remeshing: 'kept' needs one entry per triangle");
  if (!(kept_target_mm >= 0)) throw InvalidInputError("remeshing: kept_target_mm must be >= 0");
  Mesh m = to_surface_mesh(mesh, "remeshing");
  // Each face's patch is its FaceRemesh value. The remesher keeps the patch
  // of every face it splits, so the kept region can be found again for its
  // own pass.
  auto patch = m.add_property_map<Mesh::Face_index, int>("f:rvbench_patch", 0).first;
  bool any_remeshed = false;
  // Surface_mesh numbers faces in insertion order: face f is triangle f.
  for (auto f : m.faces()) {
    const FaceRemesh k = kept.empty()
                             ? FaceRemesh::Remesh
                             : kept[static_cast<std::size_t>(static_cast<Mesh::size_type>(f))];
    patch[f] = static_cast<int>(k);
    any_remeshed = any_remeshed || k == FaceRemesh::Remesh;
  }
  // CGAL 5.5 builds an AABB tree of the input for projection unless a
  // projection functor is given, even with do_project(false); the tree was
  // 7 % of the remeshing time and is never read. This functor is never
  // called (do_project is false); it would leave a vertex where it is.
  const auto vpm = get(CGAL::vertex_point, m);
  auto unused_projection = [&vpm](Mesh::Vertex_index v) { return get(vpm, v); };
  // The passes one at a time, each one's tangential relaxation called here
  // rather than inside the remesher: CGAL 5.5's relaxation reads the
  // constraint of a null edge where every face around a moved vertex is
  // degenerate (CGAL issue #7345: an out-of-bounds read), which crashed a
  // sensitivity case (segmentation fault). The constraints given here are the remesher's own (the
  // edges between the remeshed faces and the others; vertices with no
  // remeshed face stay), and the null edge reads as constrained. The result
  // is the same as with the relaxation inside: the remesher's pass does
  // nothing else between its flips and the (disabled) projection.
  auto run = [&](int patch_id, double target, int relaxation_steps) {
    for (int pass = 0; pass < p.iterations; ++pass) {
      std::vector<Mesh::Face_index> faces;
      for (auto f : m.faces())
        if (patch[f] == patch_id) faces.push_back(f);
      if (faces.empty()) return;
      PMP::isotropic_remeshing(faces, target, m,
                               CGAL::parameters::number_of_iterations(1)
                                   .number_of_relaxation_steps(0)
                                   .do_project(false)
                                   .projection_functor(unused_projection)
                                   .face_patch_map(patch));
      if (relaxation_steps <= 0) continue;
      auto remeshed = [&](Mesh::Halfedge_index h) {
        const auto f = m.face(h);
        return f != Mesh::null_face() && patch[f] == patch_id;
      };
      auto edge_constrained = [&](Mesh::Edge_index e) {
        if (e.idx() >= m.num_edges()) return true;  // the null edge of issue #7345
        const auto h = m.halfedge(e);
        const auto o = m.opposite(h);
        return m.face(h) == Mesh::null_face() || m.face(o) == Mesh::null_face() ||
               remeshed(h) != remeshed(o);
      };
      auto vertex_constrained = [&](Mesh::Vertex_index v) {
        for (auto h : CGAL::halfedges_around_target(v, m))
          if (remeshed(h) || remeshed(m.opposite(h))) return false;
        return true;
      };
      PMP::tangential_relaxation(
          m.vertices(), m,
          CGAL::parameters::number_of_iterations(static_cast<unsigned>(relaxation_steps))
              .edge_is_constrained_map(
                  boost::make_function_property_map<Mesh::Edge_index>(edge_constrained))
              .vertex_is_constrained_map(
                  boost::make_function_property_map<Mesh::Vertex_index>(vertex_constrained))
              .relax_constraints(false));
    }
  };
  if (any_remeshed) run(static_cast<int>(FaceRemesh::Remesh), p.target_edge_mm, p.relaxation_steps);
  if (kept_target_mm > 0) {
    // Without tangential relaxation: in these thin wedges every face around
    // a vertex can become degenerate, and CGAL 5.5's relaxation then reads
    // through a null halfedge (CGAL issue #7345; a sensitivity case
    // segfaulted here). Splits, collapses and flips still improve them.
    run(static_cast<int>(FaceRemesh::KeepThenRefine), kept_target_mm, 0);
    run(static_cast<int>(FaceRemesh::KeepThenRefineHalf), 0.5 * kept_target_mm, 0);
  }
  m.collect_garbage();
  if (!from_kept) return from_surface_mesh(m);
  return from_surface_mesh(m, [&](Mesh::Face_index f) {
    from_kept->push_back(patch[f] != static_cast<int>(FaceRemesh::Remesh) ? 1 : 0);
  });
}

TriangleMesh mesh_union(const std::vector<TriangleMesh>& meshes) {
  if (meshes.empty()) throw InvalidInputError("union: no meshes");
  Mesh acc = to_surface_mesh(meshes[0], "union");
  for (std::size_t k = 1; k < meshes.size(); ++k) {
    Mesh other = to_surface_mesh(meshes[k], "union");
    Mesh out;
    if (!PMP::corefine_and_compute_union(acc, other, out))
      throw AlgorithmError("union: corefinement failed (self-intersecting input?)");
    acc = std::move(out);
  }
  return from_surface_mesh(acc);
}

}  // namespace rvbench::recon
