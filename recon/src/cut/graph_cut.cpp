#include "cut/graph_cut.h"

#include <chrono>

#include "cut/cut_domain.h"
#include "cut/cut_surface.h"
#include "cut/delaunay.h"
#include "cut/dual_graph.h"
#include "cut/label_repair.h"
#include "cut/terminals.h"
#include "rvbench/errors.h"

namespace rvbench::recon {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
}  // namespace

GraphCutResult graph_cut_surface(const DensePointSet& ps, const GraphCutParams& params) {
  validate(params);
  if (ps.points.size() < 4) throw AlgorithmError("graph cut: fewer than 4 points");
  GraphCutResult result;

  auto t = Clock::now();
  const CutDomain domain = make_cut_domain(ps, params);
  const TetMesh mesh = delaunay_tetrahedralize(domain.points, params.backend);
  result.stats.tetrahedra = static_cast<int>(mesh.tets.size());
  result.delaunay_ms = ms_since(t);

  t = Clock::now();
  const Terminals terminals = assign_terminals(ps, domain, mesh, params);
  DualGraph graph(domain, mesh, terminals, params.alpha_mm);
  result.graph_ms = ms_since(t);

  t = Clock::now();
  const MinCut cut = solve_min_cut(graph, terminals);
  result.stats.graph_edges = cut.graph_edges;
  result.stats.source_tets = cut.source_tets;
  result.stats.sink_tets = cut.sink_tets;
  result.stats.flow = cut.flow;
  result.maxflow_ms = ms_since(t);

  t = Clock::now();
  LabelRepair repaired = repair_labels(ps, domain, mesh, terminals, graph, cut.inside, params);
  result.inside = std::move(repaired.inside);
  result.dropped_plane_positions_mm = std::move(repaired.dropped_plane_positions_mm);
  result.stats.repair = repaired.stats;
  result.surface = extract_cut_surface(mesh, result.inside, domain.points);
  result.extract_ms = ms_since(t);
  return result;
}

}  // namespace rvbench::recon
