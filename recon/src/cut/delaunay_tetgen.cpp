// TetGen backend (Debian libtet1.5-dev, AGPL-3+).
#define TETLIBRARY
#include <tetgen.h>

#include <mutex>

#include "cut/delaunay.h"
#include "rvbench/errors.h"

namespace rvbench::recon {

namespace {
// TetGen 1.5 is not thread-safe: each tetrahedralize() call sets global
// state, among it the static filter bounds of its exact predicates, which
// exactinit() derives from that call's bounding box. Two frames
// tetrahedralised at once (rvbench recon --jobs, study runs) then use each
// other's bounds: on the paper cohort, 3 of 10 runs of a large ED frame
// beside a small frame gave other tetrahedra than the same call alone, and
// study results changed from run to run. Calls are serialised.
std::mutex tetgen_mutex;
}  // namespace

TetMesh tetgen_delaunay(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) throw AlgorithmError("Delaunay: fewer than 4 points");
  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(points.size());
  in.pointlist = new REAL[3 * points.size()];
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int d = 0; d < 3; ++d) in.pointlist[3 * i + static_cast<std::size_t>(d)] = points[i][d];
  char switches[] = "Qnz";
  try {
    const std::lock_guard<std::mutex> lock(tetgen_mutex);
    tetrahedralize(switches, &in, &out);
  } catch (int code) {
    const char* why = code == 1    ? "out of memory"
                      : code == 2  ? "internal error"
                      : code == 3  ? "self-intersection"
                      : code == 4  ? "very small input feature"
                      : code == 5  ? "two very close input facets"
                      : code == 10 ? "invalid input"
                                   : "unknown failure";
    throw AlgorithmError(std::string("TetGen failed (code ") + std::to_string(code) + ": " + why +
                         ")");
  }
  if (out.numberoftetrahedra <= 0)
    throw AlgorithmError("TetGen produced no tetrahedra (coplanar points?)");
  if (out.numberofpoints != in.numberofpoints)
    throw AlgorithmError("TetGen changed the point count (duplicate input points?)");
  TetMesh m;
  m.tets.resize(static_cast<std::size_t>(out.numberoftetrahedra));
  m.neighbors.resize(m.tets.size());
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int j = 0; j < 4; ++j) {
      m.tets[t][static_cast<std::size_t>(j)] =
          out.tetrahedronlist[4 * t + static_cast<std::size_t>(j)];
      m.neighbors[t][static_cast<std::size_t>(j)] =
          out.neighborlist[4 * t + static_cast<std::size_t>(j)];
    }
  return m;
}

}  // namespace rvbench::recon
