#pragma once
// Topology of a labelling of a tetrahedral mesh: tunnels through the inside
// region, which make the cut surface a torus-like shape (genus > 0) where a
// ventricle is a topological sphere.
#include <cstdint>
#include <string>
#include <vector>

#include "cut/delaunay.h"
#include "recon/diagnostics.h"

namespace rvbench::recon {

/// Fills the tunnels and cavities of the outside region. The outside is
/// grown from the mesh's convex hull (as if the space beyond it were
/// outside) one tetrahedron at a time, breadth first through faces, over
/// tets with inside[t] == 0, taking a tet only when it is simple: its
/// intersection with the closure of what was grown so far (and the hull) is
/// a non-empty, connected subcomplex of its boundary with Euler
/// characteristic 1 (contractible), so that the grown region stays a ball
/// of the 3-sphere. Tets passed over are tried again until none can be
/// taken. Every outside tet left is set inside: the grown outside is a
/// ball, so the inside is its complement, also a ball (Alexander's theorem):
/// without cavities, and without tunnels (each is plugged where the growth
/// fronts met in it, one tet thick). Returns the number of tets set inside.
/// Tets with prefer[t] != 0 (e.g. those constrained outside) are grown
/// before the others whenever they are simple, so that plugs fall on the
/// others where possible; `prefer` is empty or has one entry per tet.
/// Deterministic (order of tet indices). `mesh.neighbors[t][j]` is the tet
/// across the face opposite corner j, -1 on the hull. Throws
/// InvalidInputError when `inside` or `prefer` does not have one entry per
/// tet.
int fill_outside_tunnels(const TetMesh& mesh, std::vector<std::uint8_t>& inside,
                         const std::vector<std::uint8_t>& prefer = {},
                         TunnelGrowth growth = TunnelGrowth::Simple);

/// The other way to remove a handle: cut it instead of plugging the
/// tunnel through it. The inside is grown as a ball from its deepest tet
/// (largest `depth`; ties to the lowest index), one tet at a time through
/// faces, over tets with inside[t] != 0, taking a tet only when it is
/// simple for the grown region (as in fill_outside_tunnels, with nothing
/// beyond the hull: an inside tet there is grown like any other). The
/// frontier is taken deepest first, so that the growth fronts meet, and
/// the cut falls, where the inside is thinnest: across a handle's narrowest
/// part. Every inside tet not grown is set outside: what is left is one
/// ball, without handles (with Shelling, its boundary is a 2-manifold
/// sphere, but shelling leaves rim tets behind that no shelling step
/// reaches; the default goes on with simple steps once shelling is stuck,
/// which leaves none: recon/docs/decisions/tunnel-fill.md). Returns the
/// number of tets set outside. `depth` is e.g. the distance from a tet's
/// centroid to the nearest surface point (mm).
/// Deterministic. Throws InvalidInputError when `inside` or `depth` does
/// not have one entry per tet, or a depth is not finite.
int cut_inside_handles(const TetMesh& mesh, std::vector<std::uint8_t>& inside,
                       const std::vector<double>& depth,
                       TunnelGrowth growth = TunnelGrowth::ShellingThenSimple);

/// Whether the clean-up of a labelling still holds after a few labels
/// changed, shown locally. For `clean` (a labelling whose inside tets are
/// connected through faces and whose every outside tet reaches an `anchor`
/// tet through outside tets: what keeping the largest inside component and
/// filling the cavities leaves), holds() returns true only if `inside` has
/// both properties too. It looks only near the tets whose label changed:
/// for each face-connected cluster of them and each label, the cluster's
/// tets of that label and the tets of that label next to the cluster must
/// be connected to each other, and to a tet that kept that label, within
/// four face steps of the changed tets. Then any old path of that label
/// through the cluster can go round it, and a changed tet joins the rest.
/// False means "not shown" (a changed anchor tet, more than 1/16 of the
/// tets changed, or a detour that needs more room), not "violated": the
/// caller then looks globally. One object serves many calls on one mesh.
class CleanLabelCheck {
 public:
  explicit CleanLabelCheck(std::size_t tets) : in_region_(tets, 0), seen_(tets, 0) {}
  /// Throws InvalidInputError when a label array does not have one entry per tet.
  bool holds(const TetMesh& mesh, const std::vector<std::uint8_t>& inside,
             const std::vector<std::uint8_t>& clean, const std::vector<std::uint8_t>& anchor);

 private:
  std::vector<int> in_region_, seen_;
  int epoch_ = 0;
};

}  // namespace rvbench::recon
