#pragma once
// Topological and geometric validity of a triangle mesh.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "rvbench/triangle_mesh.h"

namespace rvbench {

struct MeshValidity {
  int vertices = 0, edges = 0, faces = 0;
  int boundary_edges = 0;         ///< Edges with one face (holes).
  int non_manifold_edges = 0;     ///< Edges with more than two faces.
  int non_manifold_vertices = 0;  ///< Vertices whose faces form more than one fan.
  int inconsistent_edges = 0;  ///< Interior edges used twice in the same direction (flipped faces).
  int degenerate_faces =
      0;  ///< Repeated corners or area <= 1e-12 of the squared bounding-box diagonal.
  int self_intersecting_pairs =
      -1;  ///< Pairs of faces that intersect (CGAL); -1 when not computed (non-manifold input).
  int components = 0;
  int euler_characteristic = 0;  ///< V - E + F.
  int genus = -1;                ///< Total genus when closed and manifold, else -1.
  bool outward = false;          ///< Every component encloses a positive signed volume.

  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
  bool manifold() const { return non_manifold_edges == 0 && non_manifold_vertices == 0; }
  bool oriented() const { return inconsistent_edges == 0; }
  /// Closed, 2-manifold, consistently and outward oriented, no degenerate
  /// faces and no self-intersections.
  bool valid() const {
    return closed() && manifold() && oriented() && outward && degenerate_faces == 0 &&
           self_intersecting_pairs == 0;
  }
  /// A one-line list of the defects ("ok" when valid).
  std::string summary() const;
};

/// Vertices whose triangles do not form one fan (joined through the edges
/// they share at the vertex): the non-manifold vertices, in increasing order.
/// O(F log F); used by check_validity and by the graph cut's repair loop.
std::vector<int> non_manifold_fan_vertices(const std::vector<std::array<int, 3>>& triangles);

/// Faces (indices into mesh.triangles, increasing) with a repeated corner or
/// an area of at most 1e-12 of the squared bounding-box diagonal: what
/// MeshValidity::degenerate_faces counts. Indices must be in range.
std::vector<int> degenerate_face_indices(const TriangleMesh& mesh);

/// The pairs of faces (indices into mesh.triangles, first < second, sorted)
/// that intersect other than in a shared vertex or edge, and (f, f) for a
/// face whose corners are collinear. On a consistently oriented 2-manifold
/// these are the pairs CGAL's PMP::self_intersections reports: its rule and
/// exact predicates, applied to the triangle list without building a
/// halfedge mesh (a test compares the two). Any other triangle list is
/// searched by the same rule (faces sharing two corners meet only in a fold
/// onto each other). Throws InvalidInputError for a face with a repeated
/// corner or an out-of-range index.
std::vector<std::pair<int, int>> self_intersecting_face_pairs(const TriangleMesh& mesh);

/// self_intersecting_face_pairs restricted to the faces whose bounding boxes
/// overlap that of a face in `changed_faces` (indices into mesh.triangles):
/// every intersecting pair that has a changed face is among them. For a mesh
/// whose other faces did not move since a full search, those pairs plus the
/// earlier pairs between unchanged faces are the full answer. Throws as
/// self_intersecting_face_pairs, and for an out-of-range changed face.
std::vector<std::pair<int, int>> self_intersecting_face_pairs_near(
    const TriangleMesh& mesh, const std::vector<int>& changed_faces);

/// Checks everything MeshValidity holds. Self-intersections are searched
/// (self_intersecting_face_pairs) when the mesh is manifold and
/// consistently oriented; with
/// `intersecting_pairs` non-null they are also stored there (as
/// self_intersecting_face_pairs returns them; left empty when not checked),
/// so a caller that needs their location does not search twice. Throws
/// InvalidInputError for an empty mesh or out-of-range indices.
MeshValidity check_validity(const TriangleMesh& mesh,
                            std::vector<std::pair<int, int>>* intersecting_pairs = nullptr);

/// check_validity of a mesh made by local edits from one without
/// self-intersections: intersections are searched only among the faces
/// whose bounding boxes overlap that of a face in `changed_faces` (indices
/// into mesh.triangles; the faces an edit made or moved). That is exact for
/// such a mesh: a new intersection involves a changed face, and two faces
/// can only meet where their boxes overlap. Everything else is checked as
/// by check_validity. Throws InvalidInputError also for an out-of-range
/// changed face.
MeshValidity check_validity_after_edit(
    const TriangleMesh& mesh, const std::vector<int>& changed_faces,
    std::vector<std::pair<int, int>>* intersecting_pairs = nullptr);

}  // namespace rvbench
