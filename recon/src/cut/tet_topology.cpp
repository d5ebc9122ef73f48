// Simple-tetrahedron growth of the outside region (see tet_topology.h).
#include "cut/tet_topology.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <queue>
#include <utility>

#include "rvbench/errors.h"

namespace rvbench::recon {

namespace {
// The other two corners (local indices) of a tet given two.
std::array<int, 2> others(int i, int j) {
  std::array<int, 2> o{};
  int k = 0;
  for (int c = 0; c < 4; ++c)
    if (c != i && c != j) o[static_cast<std::size_t>(k++)] = c;
  return o;
}

int local_index(const std::array<int, 4>& tet, int v) {
  for (int c = 0; c < 4; ++c)
    if (tet[static_cast<std::size_t>(c)] == v) return c;
  return -1;
}

// Grows a region one simple tet at a time. The outside's growth counts the
// space beyond the hull as grown (`beyond_hull`); the inside's starts from
// one tet and never touches the hull.
class RegionGrowth {
 public:
  RegionGrowth(const TetMesh& m, bool shelling, bool beyond_hull)
      : m_(m), shelling_(shelling), beyond_hull_(beyond_hull) {
    std::size_t nv = 0;
    for (const auto& t : m.tets)
      for (int v : t) nv = std::max(nv, static_cast<std::size_t>(v) + 1);
    in_closure_.assign(nv, 0);
    grown_.assign(m.tets.size(), 0);
    if (!beyond_hull) return;
    // The hull's vertices belong to the closure of the space beyond it.
    for (std::size_t t = 0; t < m.tets.size(); ++t)
      for (int j = 0; j < 4; ++j)
        if (m.neighbors[t][static_cast<std::size_t>(j)] < 0)
          for (int c = 0; c < 4; ++c)
            if (c != j)
              in_closure_[static_cast<std::size_t>(m.tets[t][static_cast<std::size_t>(c)])] = 1;
  }

  bool grown(int t) const { return grown_[static_cast<std::size_t>(t)] != 0; }
  void set_shelling(bool on) { shelling_ = on; }

  void grow(int t) {
    grown_[static_cast<std::size_t>(t)] = 1;
    for (int v : m_.tets[static_cast<std::size_t>(t)]) in_closure_[static_cast<std::size_t>(v)] = 1;
  }

  // Whether adding tet t keeps the grown region (with the space beyond the
  // hull) a ball: its intersection with their closure is contractible.
  bool simple(int t) const {
    const auto& tet = m_.tets[static_cast<std::size_t>(t)];
    const auto& nb = m_.neighbors[static_cast<std::size_t>(t)];
    std::array<bool, 4> face{};  // face opposite corner j
    int faces = 0;
    for (int j = 0; j < 4; ++j) {
      const int n = nb[static_cast<std::size_t>(j)];
      face[static_cast<std::size_t>(j)] =
          n < 0 ? beyond_hull_ : grown_[static_cast<std::size_t>(n)] != 0;
      faces += face[static_cast<std::size_t>(j)];
    }
    if (faces == 4) return false;  // the whole boundary: adding t closes a cavity
    std::array<bool, 4> vert{};
    int verts = 0;
    for (int c = 0; c < 4; ++c) {
      vert[static_cast<std::size_t>(c)] =
          in_closure_[static_cast<std::size_t>(tet[static_cast<std::size_t>(c)])] != 0;
      verts += vert[static_cast<std::size_t>(c)];
    }
    if (verts == 0) return false;  // touches nothing: adding t makes a new component
    // Edges (i, j): in the closure when a face containing them is, else
    // when some tet around them is grown or they lie on the hull.
    std::array<std::array<bool, 4>, 4> edge{};
    int edges = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        if (!vert[static_cast<std::size_t>(i)] || !vert[static_cast<std::size_t>(j)]) continue;
        const auto o = others(i, j);
        const bool in =
            face[static_cast<std::size_t>(o[0])] || face[static_cast<std::size_t>(o[1])] ||
            edge_touched(t, tet[static_cast<std::size_t>(i)], tet[static_cast<std::size_t>(j)]);
        edge[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
            edge[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)] = in;
        edges += in;
      }
    if (verts - edges + faces != 1) return false;
    if (shelling_) {
      // Only through whole faces: every vertex and edge in the closure lies
      // on one of them (1 face: 3 vertices, 3 edges; 2: 4 and 5; 3: 4 and 6).
      static constexpr int kVerts[4] = {0, 3, 4, 4}, kEdges[4] = {0, 3, 5, 6};
      return faces >= 1 && verts == kVerts[faces] && edges == kEdges[faces];
    }
    // Connected: the closure's vertices joined by its edges.
    std::array<bool, 4> seen{};
    int start = 0;
    while (!vert[static_cast<std::size_t>(start)]) ++start;
    seen[static_cast<std::size_t>(start)] = true;
    int reached = 1;
    for (bool changed = true; changed;) {
      changed = false;
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
          if (seen[static_cast<std::size_t>(i)] && !seen[static_cast<std::size_t>(j)] &&
              edge[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]) {
            seen[static_cast<std::size_t>(j)] = true;
            ++reached;
            changed = true;
          }
    }
    return reached == verts;
  }

 private:
  // Whether a tet around edge (a, b) of tet t, other than t, is grown, or
  // the edge lies on the hull: walk around the edge through the faces that
  // contain it.
  bool edge_touched(int t, int a, int b) const {
    int prev = t, cur = t;
    {
      const auto& tet = m_.tets[static_cast<std::size_t>(t)];
      const auto o = others(local_index(tet, a), local_index(tet, b));
      cur = m_.neighbors[static_cast<std::size_t>(t)][static_cast<std::size_t>(o[0])];
    }
    for (int guard = 0; guard < 100000; ++guard) {
      if (cur < 0) return beyond_hull_;
      if (cur == t) return false;
      if (grown_[static_cast<std::size_t>(cur)]) return true;
      const auto& tet = m_.tets[static_cast<std::size_t>(cur)];
      const auto o = others(local_index(tet, a), local_index(tet, b));
      int next = m_.neighbors[static_cast<std::size_t>(cur)][static_cast<std::size_t>(o[0])];
      if (next == prev)
        next = m_.neighbors[static_cast<std::size_t>(cur)][static_cast<std::size_t>(o[1])];
      prev = cur;
      cur = next;
    }
    throw AlgorithmError(
        "tunnel filling: the tets around an edge do not close (inconsistent neighbours)");
  }

  const TetMesh& m_;
  bool shelling_;
  bool beyond_hull_;
  std::vector<std::uint8_t> in_closure_;
  std::vector<std::uint8_t> grown_;
};
}  // namespace

int fill_outside_tunnels(const TetMesh& mesh, std::vector<std::uint8_t>& inside,
                         const std::vector<std::uint8_t>& prefer, TunnelGrowth growth) {
  if (inside.size() != mesh.tets.size() || mesh.neighbors.size() != mesh.tets.size() ||
      (!prefer.empty() && prefer.size() != mesh.tets.size()))
    throw InvalidInputError(
        "tunnel filling: one label, one neighbour set (and one preference) per tet are needed");
  const int T = static_cast<int>(mesh.tets.size());
  RegionGrowth g(mesh, growth != TunnelGrowth::Simple, true);
  int phase = 0;
  std::vector<std::uint8_t> queued(mesh.tets.size(), 0);
  // Preferred tets first: `first` is drained before `queue`.
  std::deque<int> first, queue;
  auto enqueue = [&](int t) {
    if (!prefer.empty() && prefer[static_cast<std::size_t>(t)])
      first.push_back(t);
    else
      queue.push_back(t);
  };
  for (int t = 0; t < T; ++t) {
    if (inside[static_cast<std::size_t>(t)]) continue;
    for (int n : mesh.neighbors[static_cast<std::size_t>(t)])
      if (n < 0 && !queued[static_cast<std::size_t>(t)]) {
        queued[static_cast<std::size_t>(t)] = 1;
        enqueue(t);
      }
  }
  std::vector<int> passed;
  for (;;) {
    while (!first.empty() || !queue.empty()) {
      auto& q = first.empty() ? queue : first;
      const int t = q.front();
      q.pop_front();
      if (!g.simple(t)) {
        passed.push_back(t);
        continue;
      }
      g.grow(t);
      for (int n : mesh.neighbors[static_cast<std::size_t>(t)])
        if (n >= 0 && !inside[static_cast<std::size_t>(n)] &&
            !queued[static_cast<std::size_t>(n)]) {
          queued[static_cast<std::size_t>(n)] = 1;
          enqueue(n);
        }
    }
    // Tets passed over may be simple now that more has grown around them.
    // Each round grows at least the first of them: nothing changes between
    // its test here and in the queue.
    std::sort(passed.begin(), passed.end());
    std::vector<int> still;
    for (int t : passed) {
      if (g.simple(t))
        enqueue(t);
      else
        still.push_back(t);
    }
    passed = std::move(still);
    if (first.empty() && queue.empty()) {
      if (growth != TunnelGrowth::ShellingThenSimple || phase == 1) break;
      // Shelling is stuck: go on with simple steps from where it stopped.
      phase = 1;
      g.set_shelling(false);
      for (int t : passed) enqueue(t);
      passed.clear();
    }
  }
  int filled = 0;
  for (int t = 0; t < T; ++t)
    if (!inside[static_cast<std::size_t>(t)] && !g.grown(t)) {
      inside[static_cast<std::size_t>(t)] = 1;
      ++filled;
    }
  return filled;
}

int cut_inside_handles(const TetMesh& mesh, std::vector<std::uint8_t>& inside,
                       const std::vector<double>& depth, TunnelGrowth growth) {
  if (inside.size() != mesh.tets.size() || mesh.neighbors.size() != mesh.tets.size() ||
      depth.size() != mesh.tets.size())
    throw InvalidInputError(
        "handle cutting: one label, one neighbour set and one depth per tet are needed");
  for (double d : depth)
    if (!std::isfinite(d)) throw InvalidInputError("handle cutting: a depth is not finite");
  const int T = static_cast<int>(mesh.tets.size());
  int seed = -1;
  for (int t = 0; t < T; ++t)
    if (inside[static_cast<std::size_t>(t)] &&
        (seed < 0 || depth[static_cast<std::size_t>(t)] > depth[static_cast<std::size_t>(seed)]))
      seed = t;
  if (seed < 0) return 0;
  RegionGrowth g(mesh, growth != TunnelGrowth::Simple, false);
  // Deepest first, then lowest index: a max-heap on (depth, -index).
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry> heap;
  std::vector<std::uint8_t> queued(mesh.tets.size(), 0);
  auto push = [&](int t) {
    queued[static_cast<std::size_t>(t)] = 1;
    heap.emplace(depth[static_cast<std::size_t>(t)], -t);
  };
  auto grow = [&](int t) {
    g.grow(t);
    for (int n : mesh.neighbors[static_cast<std::size_t>(t)])
      if (n >= 0 && inside[static_cast<std::size_t>(n)] && !g.grown(n) &&
          !queued[static_cast<std::size_t>(n)])
        push(n);
  };
  grow(seed);
  // Frontier tets found not simple, to look at again once the heap is empty.
  std::vector<int> passed;
  std::vector<std::uint8_t> in_passed(mesh.tets.size(), 0);
  bool simple_phase = growth == TunnelGrowth::Simple;
  for (;;) {
    while (!heap.empty()) {
      const int t = -heap.top().second;
      heap.pop();
      queued[static_cast<std::size_t>(t)] = 0;  // pushed again when a face neighbour grows
      if (g.grown(t)) continue;
      if (g.simple(t)) {
        grow(t);
      } else if (!in_passed[static_cast<std::size_t>(t)]) {
        in_passed[static_cast<std::size_t>(t)] = 1;
        passed.push_back(t);
      }
    }
    // A tet can turn simple when a tet that shares only an edge or a vertex
    // with it grows: look at those passed over again, in index order.
    std::sort(passed.begin(), passed.end());
    std::vector<int> still;
    for (int t : passed) {
      if (g.grown(t)) {
        in_passed[static_cast<std::size_t>(t)] = 0;
      } else if (g.simple(t)) {
        in_passed[static_cast<std::size_t>(t)] = 0;
        if (!queued[static_cast<std::size_t>(t)]) push(t);
      } else {
        still.push_back(t);
      }
    }
    passed = std::move(still);
    if (!heap.empty()) continue;
    if (simple_phase || growth != TunnelGrowth::ShellingThenSimple) break;
    // Shelling is stuck: go on with simple steps from where it stopped.
    simple_phase = true;
    g.set_shelling(false);
    for (int t : passed) {
      in_passed[static_cast<std::size_t>(t)] = 0;
      if (!queued[static_cast<std::size_t>(t)]) push(t);
    }
    passed.clear();
  }
  int cut = 0;
  for (int t = 0; t < T; ++t)
    if (inside[static_cast<std::size_t>(t)] && !g.grown(t)) {
      inside[static_cast<std::size_t>(t)] = 0;
      ++cut;
    }
  return cut;
}

// See the header.
bool CleanLabelCheck::holds(const TetMesh& m, const std::vector<std::uint8_t>& inside,
                            const std::vector<std::uint8_t>& clean,
                            const std::vector<std::uint8_t>& anchor) {
  constexpr int kDepth = 4;
  const std::size_t T = m.tets.size();
  if (inside.size() != T || clean.size() != T || anchor.size() != T || in_region_.size() != T)
    throw InvalidInputError("clean-label check: one label per tet is needed");
  auto& in_region = in_region_;
  auto& seen = seen_;
  int& epoch = epoch_;
  std::vector<int> changed;
  for (std::size_t t = 0; t < T; ++t)
    if (inside[t] != clean[t]) {
      if (anchor[t] || changed.size() > T / 16) return false;
      changed.push_back(static_cast<int>(t));
    }
  if (changed.empty()) return true;
  auto is_changed = [&](int t) {
    return inside[static_cast<std::size_t>(t)] != clean[static_cast<std::size_t>(t)];
  };
  const int region = ++epoch;
  std::vector<int> layer = changed, next;
  for (int t : changed) in_region[static_cast<std::size_t>(t)] = region;
  for (int d = 0; d < kDepth; ++d) {
    next.clear();
    for (int t : layer)
      for (int n : m.neighbors[static_cast<std::size_t>(t)])
        if (n >= 0 && in_region[static_cast<std::size_t>(n)] != region) {
          in_region[static_cast<std::size_t>(n)] = region;
          next.push_back(n);
        }
    std::swap(layer, next);
  }
  const int clustered = ++epoch;
  std::vector<int> todo;
  for (int c0 : changed) {
    if (seen[static_cast<std::size_t>(c0)] == clustered) continue;
    // The face-connected cluster of changed tets around c0.
    std::vector<int> cluster{c0};
    seen[static_cast<std::size_t>(c0)] = clustered;
    for (std::size_t i = 0; i < cluster.size(); ++i)
      for (int n : m.neighbors[static_cast<std::size_t>(cluster[i])])
        if (n >= 0 && is_changed(n) && seen[static_cast<std::size_t>(n)] != clustered) {
          seen[static_cast<std::size_t>(n)] = clustered;
          cluster.push_back(n);
        }
    for (const std::uint8_t label : {std::uint8_t{1}, std::uint8_t{0}}) {
      std::vector<int> seeds;
      for (int t : cluster) {
        if (inside[static_cast<std::size_t>(t)] == label) seeds.push_back(t);
        for (int n : m.neighbors[static_cast<std::size_t>(t)])
          if (n >= 0 && inside[static_cast<std::size_t>(n)] == label) seeds.push_back(n);
      }
      if (seeds.empty()) return false;
      // Visits are marked in in_region (seen holds the cluster marks) and
      // set back to `region` afterwards.
      const int mark = ++epoch;
      todo.assign(1, seeds.front());
      in_region[static_cast<std::size_t>(seeds.front())] = mark;
      bool anchored = false;
      std::vector<int> visited{seeds.front()};
      while (!todo.empty()) {
        const int t = todo.back();
        todo.pop_back();
        anchored = anchored || clean[static_cast<std::size_t>(t)] == label;
        for (int n : m.neighbors[static_cast<std::size_t>(t)]) {
          if (n < 0 || inside[static_cast<std::size_t>(n)] != label) continue;
          const int r = in_region[static_cast<std::size_t>(n)];
          if (r != region) continue;  // outside the region, or already visited
          in_region[static_cast<std::size_t>(n)] = mark;
          visited.push_back(n);
          todo.push_back(n);
        }
      }
      bool all = true;
      for (int t : seeds) all = all && in_region[static_cast<std::size_t>(t)] == mark;
      for (int t : visited)
        in_region[static_cast<std::size_t>(t)] = region;  // back into the region
      if (!anchored || !all) return false;
    }
  }
  return true;
}

}  // namespace rvbench::recon
