#include "cut/label_repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <span>

#include "boundary.h"
#include "rvbench/errors.h"

namespace rvbench::recon {
using detail::boundary_faces;
using detail::boundary_genus;
using detail::components;
using detail::kFace;
using Eigen::Vector3d;

namespace {

// Rounds of the local manifold repair before the blunt rule takes over, then
// rounds of the blunt rule growing, then shrinking, before it gives up.
constexpr int kLocal = 12, kGrow = 20, kShrink = 10;
// The repair's fan flips can open a handle again (filling the outside fan
// at a pinch joins two inside fans): then the tunnels are filled again and
// the repair repeated, up to this many times.
constexpr int kTopologyRounds = 4;

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b))) << 32) |
         static_cast<std::uint32_t>(std::max(a, b));
}

// The state shared by the repair's steps: the labels, the defect lists kept
// up to date between rounds, and what the steps count.
class LabelRepairer {
 public:
  LabelRepairer(const DensePointSet& ps, const CutDomain& domain, const TetMesh& mesh,
                const Terminals& terminals, DualGraph& graph,
                const std::vector<std::uint8_t>& cut_inside, const GraphCutParams& params)
      : ps_(ps),
        pts_(domain.points),
        n_data_(domain.data_count),
        mesh_(mesh),
        fixed_(terminals.fixed),
        box_tet_(terminals.box_tet),
        six_volume_(terminals.six_volume),
        held_by_measured_(terminals.held_by_measured),
        graph_(graph),
        params_(params),
        T_(mesh.tets.size()),
        inside_(cut_inside),
        cut_inside_(cut_inside),
        clean_check_(mesh.tets.size()),
        sink_(mesh.tets.size(), 0),
        vertex_bad_(domain.points.size(), 0),
        candidate_(domain.points.size(), 0) {
    for (std::size_t t = 0; t < T_; ++t) sink_[t] = fixed_[t] < 0;
    index_vertex_tets();
  }

  LabelRepair run() {
    try {
      label();
    } catch (const AlgorithmError&) {
      // Where the repair cannot make the surface manifold without them, the
      // blunt rule may fill tets held outside as well (the fallback rule),
      // from the cut's labels: a few frames of the sensitivity study's
      // no-interpolation ablation need it.
      inside_ = cut_inside_;
      cleaned_.clear();
      after_repair_.clear();
      repaired_after_repair_ = 0;
      edge_bad_.clear();
      std::fill(vertex_bad_.begin(), vertex_bad_.end(), 0);
      std::fill(candidate_.begin(), candidate_.end(), 0);
      detected_.clear();
      growth_ = TunnelGrowth::Simple;
      r_.stats.repaired_tets = r_.stats.tunnel_tets = r_.stats.tunnel_sink_tets =
          r_.stats.handle_cut_tets = 0;
      r_.stats.tunnel_fill_undone = false;
      r_.stats.tunnel_growth = TunnelGrowth::Simple;
      fill_held_ = true;
      r_.stats.repair_filled_held = true;
      label();
    }
    r_.inside = std::move(inside_);
    return std::move(r_);
  }

 private:
  // The labels and the topology counts of the result, saved and put back.
  struct Outcome {
    std::vector<std::uint8_t> inside;
    int tunnel = 0, sink = 0, repaired = 0, cut = 0;
    bool undone = false;
    TunnelGrowth growth = TunnelGrowth::Simple;
  };

  // The labelling from the cut's labels: clean-up, manifold repair, tunnel
  // filling and its retries.
  void label() {
    clean_components();
    run_rounds(0);
    if (!after_repair_.empty() && boundary_genus(boundary_faces(mesh_, inside_, pts_)) > 0)
      retry_other_growths();
  }

  // ---- the inside as one component without cavities ------------------------

  // Keep the largest inside component; fill enclosed outside cavities. Run
  // again after every repair step: growing can enclose a new cavity.
  // Between repair steps only a few labels change: when CleanLabelCheck
  // shows that the last clean-up's result still holds (one inside
  // component, no cavity), the global search, which would change nothing,
  // is skipped.
  void clean_components() {
    if (!cleaned_.empty() && clean_check_.holds(mesh_, inside_, cleaned_, box_tet_)) {
      cleaned_ = inside_;
      return;
    }
    int count = 0;
    const auto comp = components(mesh_, inside_, 1, count);
    if (count == 0) throw AlgorithmError("graph cut: the minimum cut is empty");
    keep_largest_inside_component(comp, count);
    fill_cavities();
    cleaned_ = inside_;
  }

  void keep_largest_inside_component(const std::vector<int>& comp, int count) {
    std::vector<double> volume(static_cast<std::size_t>(count), 0.0);
    for (std::size_t t = 0; t < T_; ++t)
      if (inside_[t]) volume[static_cast<std::size_t>(comp[t])] += six_volume_[t];
    const int keep =
        static_cast<int>(std::max_element(volume.begin(), volume.end()) - volume.begin());
    std::map<long long, std::pair<double, double>> held;  // contour -> (held volume, dropped)
    double dropped = 0;
    for (std::size_t t = 0; t < T_; ++t) {
      const bool drop = inside_[t] && comp[t] != keep;
      if (report_drops_ && held_by_measured_[t] >= 0 && fixed_[t] > 0) {
        auto& h = held[held_by_measured_[t]];
        h.first += six_volume_[t];
        if (drop) h.second += six_volume_[t];
      }
      if (drop) {
        inside_[t] = 0;
        dropped += six_volume_[t];
      }
    }
    if (!report_drops_) return;
    // Only what the cut itself left apart: later drops are pieces the
    // repair's emptying splits off. A contour counts as left out when most
    // of what it holds inside is dropped; fragments (a crescent's horn tips
    // on an apical slice) leave the contour in the surface.
    r_.stats.dropped_inside_ml = dropped / 6000.0;
    std::set<int> planes;
    for (const auto& [id, h] : held)
      if (h.second > 0.5 * h.first) planes.insert(plane_of_contour_id(id));
    for (int pl : planes)
      r_.dropped_plane_positions_mm.push_back(ps_.planes[static_cast<std::size_t>(pl)].position_mm);
    std::sort(r_.dropped_plane_positions_mm.begin(), r_.dropped_plane_positions_mm.end());
    report_drops_ = false;
  }

  void fill_cavities() {
    int count = 0;
    const auto out_comp = components(mesh_, inside_, 0, count);
    std::vector<bool> touches_box(static_cast<std::size_t>(count), false);
    for (std::size_t t = 0; t < T_; ++t)
      if (!inside_[t] && box_tet_[t]) touches_box[static_cast<std::size_t>(out_comp[t])] = true;
    for (std::size_t t = 0; t < T_; ++t)
      if (!inside_[t] && !touches_box[static_cast<std::size_t>(out_comp[t])]) inside_[t] = 1;
  }

  // ---- tunnels ----------------------------------------------------------------

  // Tunnels through thin parts (the crescent's horns) make handles; the
  // outside is grown as a ball and what it cannot reach is inside.
  void fill_tunnels() {
    const std::vector<std::uint8_t> before = inside_;
    r_.stats.tunnel_tets += fill_outside_tunnels(mesh_, inside_, sink_, growth_);
    for (std::size_t t = 0; t < T_; ++t)
      r_.stats.tunnel_sink_tets += sink_[t] && inside_[t] && !before[t];
  }

  Outcome save() const {
    return Outcome{inside_,
                   r_.stats.tunnel_tets,
                   r_.stats.tunnel_sink_tets,
                   r_.stats.repaired_tets,
                   r_.stats.handle_cut_tets,
                   r_.stats.tunnel_fill_undone,
                   r_.stats.tunnel_growth};
  }
  void restore(const Outcome& o) {
    inside_ = o.inside;
    r_.stats.tunnel_tets = o.tunnel;
    r_.stats.tunnel_sink_tets = o.sink;
    r_.stats.repaired_tets = o.repaired;
    r_.stats.handle_cut_tets = o.cut;
    r_.stats.tunnel_fill_undone = o.undone;
    r_.stats.tunnel_growth = o.growth;
  }
  // Back to the labels (and counts) from before the last fill.
  void undo_fill() {
    restore(before_fill_);
    r_.stats.tunnel_fill_undone = true;
  }
  // A plug through the padded box's tets (the box is sink; only a fill can
  // set them inside) puts a box corner on the surface, tens of mm from the
  // data, and smoothing then pulls it into a spike.
  bool box_inside() const {
    for (std::size_t t = 0; t < T_; ++t)
      if (inside_[t] && box_tet_[t]) return true;
    return false;
  }
  double tet_volume(int t) const { return six_volume_[static_cast<std::size_t>(t)] / 6; }
  double inside_volume() const {
    double v = 0;
    for (std::size_t t = 0; t < T_; ++t)
      if (inside_[t]) v += tet_volume(static_cast<int>(t));
    return v;
  }

  // Manifold repair, then tunnel filling and repair again, from round
  // `first_round` on.
  void run_rounds(int first_round) {
    for (int topology_round = first_round;; ++topology_round) {
      // After a fill the defect lists (empty: the repair had finished) are
      // brought up to date where labels changed, as in any later iteration.
      bool undone = false;
      try {
        repair_manifold(topology_round == 0 ? 0 : 1);
      } catch (const AlgorithmError&) {
        // A repair after a fill that fails gives way to the manifold surface
        // before that fill (handles and all); the first repair's failure is
        // the frame's.
        if (topology_round == 0) throw;
        undo_fill();
        undone = true;
      }
      if (!undone && topology_round > 0) {
        // The repair after a fill may grow far beyond the plugs (its blunt
        // rule fills everything around a stubborn defect), or the plug may
        // reach the padded box: then the handle is the smaller error, and
        // the surface before the fill is kept (the other fills and the
        // handle cut are tried from there).
        const double now = inside_volume();
        if (box_inside() || std::abs(now - volume_before_fill_) >
                                params_.max_tunnel_fill_volume_fraction * volume_before_fill_) {
          undo_fill();
          undone = true;
        }
      }
      if (undone || !params_.fill_tunnels || topology_round + 1 >= kTopologyRounds) break;
      if (boundary_genus(boundary_faces(mesh_, inside_, pts_)) == 0) break;
      if (topology_round == 0) {
        after_repair_ = inside_;
        repaired_after_repair_ = r_.stats.repaired_tets;
      }
      before_fill_ = save();
      volume_before_fill_ = inside_volume();
      fill_tunnels();
    }
  }

  // Handles are left: the repair after a simple fill opened them again, or
  // the fill was undone. From the first repair's labels, try again: plug
  // the tunnels by shelling until it is stuck and simple steps after that,
  // or by shelling alone (a fill that needs no repair); or cut the handles
  // instead, growing the inside from its deepest tet (by shelling and then
  // simple steps: shelling alone leaves rim tets behind). Of those that
  // leave no handle, the one of least energy (the cut's objective, which
  // counts held facets too: a fill or a handle cut may relabel held tets)
  // is kept, else the simple fill's result. A plug of a wide handle is a
  // membrane one tet thick spanning it; cutting the handle across its
  // narrowest part costs less where the handle is thin.
  void retry_other_growths() {
    // Depth of a tet for the cut: its centroid's distance to the point set.
    std::vector<double> depth(T_, 0.0);
    for (std::size_t t = 0; t < T_; ++t) {
      if (!after_repair_[t]) continue;
      Vector3d c = Vector3d::Zero();
      double bound2 = std::numeric_limits<double>::infinity();
      for (int v : mesh_.tets[t]) c += 0.25 * pts_[static_cast<std::size_t>(v)];
      for (int v : mesh_.tets[t])
        if (static_cast<std::size_t>(v) < n_data_)
          bound2 = std::min(bound2, detail::squared(c, pts_[static_cast<std::size_t>(v)]));
      if (!std::isfinite(bound2)) continue;  // a box tet: not inside
      depth[t] = graph_.distance_to_data(c, bound2);
    }
    const Outcome simple_outcome = save();
    std::optional<Outcome> best;
    double best_energy = std::numeric_limits<double>::infinity();
    struct Candidate {
      bool cut;
      TunnelGrowth growth;
    };
    for (const Candidate k : {Candidate{false, TunnelGrowth::ShellingThenSimple},
                              Candidate{false, TunnelGrowth::Shelling},
                              Candidate{true, TunnelGrowth::ShellingThenSimple}}) {
      inside_ = after_repair_;
      detected_ = after_repair_;
      edge_bad_.clear();
      std::fill(vertex_bad_.begin(), vertex_bad_.end(), 0);
      std::fill(candidate_.begin(), candidate_.end(), 0);
      r_.stats.tunnel_tets = r_.stats.tunnel_sink_tets = r_.stats.handle_cut_tets = 0;
      r_.stats.repaired_tets = repaired_after_repair_;
      r_.stats.tunnel_fill_undone = false;
      r_.stats.tunnel_growth = k.growth;
      growth_ = k.growth;
      before_fill_ = save();
      volume_before_fill_ = inside_volume();
      if (k.cut)
        r_.stats.handle_cut_tets = cut_inside_handles(mesh_, inside_, depth, k.growth);
      else
        fill_tunnels();
      run_rounds(1);
      if (box_inside() || boundary_genus(boundary_faces(mesh_, inside_, pts_)) != 0) continue;
      const double e = graph_.energy(inside_);
      if (e < best_energy) {
        best_energy = e;
        best = save();
      }
    }
    restore(best ? *best : simple_outcome);
  }

  // ---- manifold repair ----------------------------------------------------------

  // The tets around each vertex, ascending, in one array (counting sort).
  void index_vertex_tets() {
    vt_start_.assign(pts_.size() + 1, 0);
    vt_tets_.resize(4 * T_);
    for (std::size_t t = 0; t < T_; ++t)
      for (int v : mesh_.tets[t]) ++vt_start_[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < pts_.size(); ++v) vt_start_[v + 1] += vt_start_[v];
    std::vector<int> fill(vt_start_.begin(), vt_start_.end() - 1);
    for (std::size_t t = 0; t < T_; ++t)
      for (int v : mesh_.tets[t])
        vt_tets_[static_cast<std::size_t>(fill[static_cast<std::size_t>(v)]++)] =
            static_cast<int>(t);
  }
  std::span<const int> vertex_tets(int v) const {
    const auto b = static_cast<std::size_t>(vt_start_[static_cast<std::size_t>(v)]);
    const auto e = static_cast<std::size_t>(vt_start_[static_cast<std::size_t>(v) + 1]);
    return {vt_tets_.data() + b, e - b};
  }
  std::vector<int> edge_tets(int a, int b) const {
    std::vector<int> around;
    const auto ta = vertex_tets(a);
    const auto tb = vertex_tets(b);
    std::set_intersection(ta.begin(), ta.end(), tb.begin(), tb.end(), std::back_inserter(around));
    return around;
  }
  bool is_box_tet(int t) const { return box_tet_[static_cast<std::size_t>(t)] != 0; }

  // The repair proper: local rounds, then the blunt rule, until no defect is
  // left. Throws AlgorithmError when the blunt rule's rounds run out.
  void repair_manifold(int first_iteration) {
    std::size_t fewest = std::numeric_limits<std::size_t>::max();
    int since_fewer = 0;
    int blunt_from = kLocal;  // first iteration of the blunt rule
    for (int iteration = first_iteration;; ++iteration) {
      if (iteration > 0) clean_components();
      std::vector<std::pair<int, int>> bad_edges;
      std::vector<int> bad_vertices;
      find_defects(iteration == 0, bad_edges, bad_vertices);
      detected_ = inside_;
      if (bad_edges.empty() && bad_vertices.empty()) break;
      // The local rule can stall (clean_components refills an enclosed fan
      // it emptied, or a fix moves the defect next door): two rounds without
      // fewer defects end it.
      const std::size_t defects = bad_edges.size() + bad_vertices.size();
      if (defects < fewest)
        fewest = defects, since_fewer = 0;
      else
        ++since_fewer;
      if (iteration < blunt_from && since_fewer >= 2) blunt_from = iteration;
      if (iteration >= blunt_from + kGrow + kShrink)
        throw AlgorithmError("graph cut: the surface could not be made manifold (" +
                             std::to_string(bad_edges.size()) + " edges, " +
                             std::to_string(bad_vertices.size()) + " vertices left)");
      if (iteration < blunt_from) {
        for (const auto& [a, b] : bad_edges) repair_locally(edge_tets(a, b), {a, b}, 2);
        for (int v : bad_vertices) repair_locally(vertex_tets(v), {v, v}, 1);
        continue;
      }
      blunt_round(bad_edges, bad_vertices, iteration < blunt_from + kGrow);
    }
  }

  // Defects are found in full once, then updated where labels changed: the
  // status of a vertex (an edge) depends only on the tets that contain it
  // (both ends), so only the vertices of relabelled tets need a new look.
  // The lists are the full detection's, in its order.
  void find_defects(bool in_full, std::vector<std::pair<int, int>>& bad_edges,
                    std::vector<int>& bad_vertices) {
    if (in_full) {
      detail::non_manifold(boundary_faces(mesh_, inside_, pts_), bad_edges, bad_vertices);
      for (const auto& [a, b] : bad_edges) edge_bad_.insert(edge_key(a, b));
      for (int v : bad_vertices) vertex_bad_[static_cast<std::size_t>(v)] = 1;
      return;
    }
    std::vector<int> touched;
    for (std::size_t t = 0; t < T_; ++t)
      if (inside_[t] != detected_[t])
        for (int v : mesh_.tets[t])
          if (!candidate_[static_cast<std::size_t>(v)]) {
            candidate_[static_cast<std::size_t>(v)] = 1;
            touched.push_back(v);
          }
    for (int v : touched) {
      // Edges at v that no longer bound anything are not revisited by the
      // fan: drop v's edges (as the smaller end) first. An edge can only
      // change when both its ends are touched, so each is looked at again.
      const auto from = static_cast<std::uint64_t>(static_cast<std::uint32_t>(v)) << 32;
      edge_bad_.erase(edge_bad_.lower_bound(from),
                      edge_bad_.lower_bound(from + (std::uint64_t{1} << 32)));
      recheck_vertex(v);
      candidate_[static_cast<std::size_t>(v)] = 0;
    }
    for (const auto key : edge_bad_)
      bad_edges.emplace_back(static_cast<int>(key >> 32), static_cast<int>(key & 0xffffffffu));
    for (std::size_t v = 0; v < pts_.size(); ++v)
      if (vertex_bad_[v]) bad_vertices.push_back(static_cast<int>(v));
  }

  // The boundary fan around v from the tets that contain it: updates the
  // status of v and of the edges at v.
  void recheck_vertex(int v) {
    fan_.clear();
    for (int t : vertex_tets(v)) {
      if (!inside_[static_cast<std::size_t>(t)]) continue;
      const auto& q = mesh_.tets[static_cast<std::size_t>(t)];
      for (int j = 0; j < 4; ++j) {
        if (q[static_cast<std::size_t>(j)] == v)
          continue;  // the face opposite v does not contain it
        const int n = mesh_.neighbors[static_cast<std::size_t>(t)][static_cast<std::size_t>(j)];
        if (n >= 0 && inside_[static_cast<std::size_t>(n)]) continue;
        std::array<int, 2> o{};
        int k = 0;
        for (int c = 0; c < 3; ++c) {
          const int w = q[static_cast<std::size_t>(kFace[j][c])];
          if (w != v) o[static_cast<std::size_t>(k++)] = w;
        }
        fan_.push_back(o);
      }
    }
    ends_.clear();
    for (std::size_t f = 0; f < fan_.size(); ++f)
      for (int w : fan_[f]) ends_.emplace_back(w, static_cast<int>(f));
    std::sort(ends_.begin(), ends_.end());
    fan_parent_.resize(fan_.size());
    std::iota(fan_parent_.begin(), fan_parent_.end(), 0);
    auto root = [&](int x) {
      while (fan_parent_[static_cast<std::size_t>(x)] != x)
        x = fan_parent_[static_cast<std::size_t>(x)] =
            fan_parent_[static_cast<std::size_t>(fan_parent_[static_cast<std::size_t>(x)])];
      return x;
    };
    for (std::size_t i = 0; i < ends_.size();) {
      std::size_t j = i;
      while (j < ends_.size() && ends_[j].first == ends_[i].first) ++j;
      const auto key = edge_key(v, ends_[i].first);
      if (j - i != 2)
        edge_bad_.insert(key);
      else
        edge_bad_.erase(key);
      for (std::size_t k = i + 1; k < j; ++k)
        fan_parent_[static_cast<std::size_t>(root(ends_[k].second))] = root(ends_[i].second);
      i = j;
    }
    int roots = 0;
    for (std::size_t f = 0; f < fan_.size(); ++f)
      roots += root(static_cast<int>(f)) == static_cast<int>(f);
    vertex_bad_[static_cast<std::size_t>(v)] = fan_.size() >= 2 && roots > 1;
  }

  // Local rule. Around a non-manifold edge (vertex), the tets sharing it
  // split into inside and outside fans joined through their faces that
  // contain the edge (vertex). The cheapest of these, by tet volume, is
  // applied: fill every outside fan but the largest, fill all of them,
  // empty every inside fan but the largest, or empty all of them. Box tets
  // are never filled; other constrained tets count ten times their volume.
  // (Filling or emptying everything around a vertex with thousands of tets,
  // an apex, was what inflated real frames.) `around`: sorted tets
  // containing every vertex of `key` (one or two).
  void repair_locally(std::span<const int> around, std::array<int, 2> key, int key_size) {
    auto contains_key = [&](int t, int j) {  // face j of tet t (opposite corner j) holds the key
      const auto& q = mesh_.tets[static_cast<std::size_t>(t)];
      for (int k = 0; k < key_size; ++k)
        if (q[static_cast<std::size_t>(j)] == key[static_cast<std::size_t>(k)]) return false;
      return true;
    };
    std::vector<int> comp(around.size(), -1);
    std::vector<std::vector<int>> fans[2];  // [label] -> fans (indices into around)
    for (std::size_t s0 = 0; s0 < around.size(); ++s0) {
      if (comp[s0] >= 0) continue;
      const std::uint8_t label = inside_[static_cast<std::size_t>(around[s0])];
      std::vector<int> fan{static_cast<int>(s0)}, todo{static_cast<int>(s0)};
      comp[s0] = 1;
      while (!todo.empty()) {
        const int i = todo.back();
        todo.pop_back();
        const int t = around[static_cast<std::size_t>(i)];
        for (int j = 0; j < 4; ++j) {
          if (!contains_key(t, j)) continue;
          const int n = mesh_.neighbors[static_cast<std::size_t>(t)][static_cast<std::size_t>(j)];
          if (n < 0 || inside_[static_cast<std::size_t>(n)] != label) continue;
          const auto it = std::lower_bound(around.begin(), around.end(), n);
          if (it == around.end() || *it != n) continue;
          const auto k = static_cast<std::size_t>(it - around.begin());
          if (comp[k] >= 0) continue;
          comp[k] = 1;
          fan.push_back(static_cast<int>(k));
          todo.push_back(static_cast<int>(k));
        }
      }
      fans[label].push_back(std::move(fan));
    }
    if (fans[0].size() <= 1 && fans[1].size() <= 1) return;  // manifold here now
    constexpr double kInf = std::numeric_limits<double>::infinity();
    auto fan_cost = [&](const std::vector<int>& fan, bool to_inside) {
      double c = 0;
      for (int i : fan) {
        const int t = around[static_cast<std::size_t>(i)];
        if (to_inside && is_box_tet(t)) return kInf;
        c += tet_volume(t) * (fixed_[static_cast<std::size_t>(t)] != 0 ? 10.0 : 1.0);
      }
      return c;
    };
    // Options: (label to flip, keep the largest fan of that label?)
    double best = kInf;
    int best_label = -1;
    bool best_keep = false;
    for (int label = 0; label < 2; ++label) {
      std::vector<double> costs;
      for (const auto& fan : fans[label]) costs.push_back(fan_cost(fan, label == 0));
      const double all = std::accumulate(costs.begin(), costs.end(), 0.0);
      if (all < best) best = all, best_label = label, best_keep = false;
      if (costs.size() >= 2) {
        const double but_largest = all - *std::max_element(costs.begin(), costs.end());
        if (but_largest < best) best = but_largest, best_label = label, best_keep = true;
      }
    }
    if (best_label < 0)
      return;  // nothing allowed (box tets all around): the iteration limit reports it
    auto& chosen = fans[best_label];
    std::size_t keep = chosen.size();
    if (best_keep) {
      double largest = -1;
      for (std::size_t f = 0; f < chosen.size(); ++f) {
        const double c = fan_cost(chosen[f], best_label == 0);
        if (c > largest) largest = c, keep = f;
      }
    }
    for (std::size_t f = 0; f < chosen.size(); ++f) {
      if (f == keep) continue;
      for (int i : chosen[f]) {
        inside_[static_cast<std::size_t>(around[static_cast<std::size_t>(i)])] =
            best_label == 0 ? 1 : 0;
        ++r_.stats.repaired_tets;
      }
    }
  }

  // Blunt rule, where the local rule cycles between two states: around each
  // defect, every outside tet is filled or every inside tet emptied,
  // whichever costs less (tet volumes, tets held to a terminal ten times, as
  // in the local rule; box tets are never filled), and after emptying the
  // largest inside component is kept. The fallback rule (fill_held_) fills
  // every outside tet but box tets while `grow`, then empties
  // (recon/docs/decisions/manifold-repair-blunt-rule.md).
  void blunt_round(const std::vector<std::pair<int, int>>& bad_edges,
                   const std::vector<int>& bad_vertices, bool grow) {
    bool emptied = false;
    const std::vector<std::uint8_t> before_blunt =
        fill_held_ ? std::vector<std::uint8_t>{} : inside_;
    const double volume_before_blunt = fill_held_ ? 0.0 : inside_volume();
    const int repaired_before_blunt = r_.stats.repaired_tets;
    flip_all(bad_edges, bad_vertices, grow, /*force_fill=*/false, emptied);
    // An emptying that cuts off more than max_tunnel_fill_volume_fraction
    // of the inside (a part held only through the defect, dropped as a
    // smaller component) gives way to filling at every defect of the round.
    if (!fill_held_ && emptied &&
        inside_volume() < (1 - params_.max_tunnel_fill_volume_fraction) * volume_before_blunt) {
      inside_ = before_blunt;
      r_.stats.repaired_tets = repaired_before_blunt;
      emptied = false;
      flip_all(bad_edges, bad_vertices, grow, /*force_fill=*/true, emptied);
    }
  }

  void flip_all(const std::vector<std::pair<int, int>>& bad_edges,
                const std::vector<int>& bad_vertices, bool grow, bool force_fill, bool& emptied) {
    for (const auto& [a, b] : bad_edges) flip_around(edge_tets(a, b), grow, force_fill, emptied);
    for (int v : bad_vertices) flip_around(vertex_tets(v), grow, force_fill, emptied);
    if (!emptied) return;
    // Emptying may split the inside: keep its largest component again.
    int count = 0;
    const auto comp = components(mesh_, inside_, 1, count);
    if (count == 0) throw AlgorithmError("graph cut: manifold repair removed the whole surface");
    std::vector<int> sizes(static_cast<std::size_t>(count), 0);
    for (std::size_t t = 0; t < T_; ++t)
      if (inside_[t]) ++sizes[static_cast<std::size_t>(comp[t])];
    const int keep = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
    for (std::size_t t = 0; t < T_; ++t)
      if (inside_[t] && comp[t] != keep) inside_[t] = 0;
  }

  void flip_around(std::span<const int> tets, bool grow, bool force_fill, bool& emptied) {
    bool fill = grow;
    if (!fill_held_) {
      double fill_cost = 0, empty_cost = 0;
      for (int t : tets) {
        const auto ut = static_cast<std::size_t>(t);
        const double w = tet_volume(t) * (fixed_[ut] != 0 ? 10.0 : 1.0);
        if (inside_[ut])
          empty_cost += w;
        else if (is_box_tet(t))
          fill_cost = std::numeric_limits<double>::infinity();
        else
          fill_cost += w;
      }
      fill = force_fill || fill_cost <= empty_cost;
    } else if (!grow) {
      emptied = true;  // the fallback keeps the largest component after every emptying round
    }
    for (int t : tets) {
      const auto ut = static_cast<std::size_t>(t);
      if (fill && !inside_[ut] && !is_box_tet(t)) {
        inside_[ut] = 1;
        ++r_.stats.repaired_tets;
      } else if (!fill && inside_[ut]) {
        inside_[ut] = 0;
        emptied = true;
        ++r_.stats.repaired_tets;
      }
    }
  }

  const DensePointSet& ps_;
  const std::vector<Vector3d>& pts_;
  const std::size_t n_data_;
  const TetMesh& mesh_;
  const std::vector<std::int8_t>& fixed_;
  const std::vector<std::uint8_t>& box_tet_;
  const std::vector<double>& six_volume_;
  const std::vector<long long>& held_by_measured_;
  DualGraph& graph_;
  const GraphCutParams& params_;
  const std::size_t T_;

  LabelRepair r_;
  std::vector<std::uint8_t> inside_;
  const std::vector<std::uint8_t>& cut_inside_;
  std::vector<std::uint8_t> cleaned_;  // the labels after the last clean-up
  CleanLabelCheck clean_check_;
  bool report_drops_ = true;
  std::vector<std::uint8_t> sink_;
  TunnelGrowth growth_ = TunnelGrowth::Simple;
  bool fill_held_ = false;  // the fallback rule: the blunt rule may fill tets held outside
  std::vector<int> vt_start_, vt_tets_;
  std::vector<std::uint8_t> vertex_bad_, candidate_;
  std::set<std::uint64_t> edge_bad_;
  std::vector<std::uint8_t> detected_;   // labels at the last detection
  std::vector<std::array<int, 2>> fan_;  // recheck_vertex: the other two vertices of each face
  std::vector<int> fan_parent_;
  std::vector<std::pair<int, int>> ends_;  // (other vertex, fan face)
  Outcome before_fill_;
  double volume_before_fill_ = 0;
  // The labels after the first repair (before any fill), for a retry with
  // another growth.
  std::vector<std::uint8_t> after_repair_;
  int repaired_after_repair_ = 0;
};

}  // namespace

LabelRepair repair_labels(const DensePointSet& points, const CutDomain& domain, const TetMesh& mesh,
                          const Terminals& terminals, DualGraph& graph,
                          const std::vector<std::uint8_t>& cut_inside,
                          const GraphCutParams& params) {
  return LabelRepairer(points, domain, mesh, terminals, graph, cut_inside, params).run();
}

}  // namespace rvbench::recon
