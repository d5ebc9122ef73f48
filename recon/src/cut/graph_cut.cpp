#include "recon/cut/graph_cut.h"

#include <chrono>

#include "recon/cut/cut_domain.h"
#include "recon/cut/cut_surface.h"
#include "recon/cut/delaunay.h"
#include "recon/cut/dual_graph.h"
#include "recon/cut/label_repair.h"
#include "recon/cut/terminals.h"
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
  result.tetrahedra = static_cast<int>(mesh.tets.size());
  result.delaunay_ms = ms_since(t);

  t = Clock::now();
  const Terminals terminals = assign_terminals(ps, domain, mesh, params);
  DualGraph graph(domain, mesh, terminals, params.alpha_mm);
  result.graph_ms = ms_since(t);

  t = Clock::now();
  const MinCut cut = solve_min_cut(graph, terminals);
  result.graph_edges = cut.graph_edges;
  result.source_tets = cut.source_tets;
  result.sink_tets = cut.sink_tets;
  result.flow = cut.flow;
  result.maxflow_ms = ms_since(t);

  t = Clock::now();
  static_cast<LabelRepair&>(result) =
      repair_labels(ps, domain, mesh, terminals, graph, cut.inside, params);
  result.surface = extract_cut_surface(mesh, result.inside, domain.points);
  result.extract_ms = ms_since(t);
  return result;
}

void validate(const GraphCutParams& p) {
  if (!(p.alpha_mm >= 0)) throw InvalidInputError("graph cut: alpha_mm must be >= 0");
  if (!(p.box_padding_mm > 0)) throw InvalidInputError("graph cut: box_padding_mm must be > 0");
  if (!(p.apex_axis_end_fraction > 0.05 && p.apex_axis_end_fraction <= 1))
    throw InvalidInputError("graph cut: apex_axis_end_fraction must be in (0.05, 1]");
}

}  // namespace rvbench::recon
