#pragma once
// The smoothing and remeshing tests' shared input.
#include "cut/graph_cut.h"
#include "frame_stages.h"
#include "phantoms/phantom.h"
#include "recon/reconstruct.h"

namespace rvbench::test_support {

/// The raw graph-cut surface of a crescent frame (8 mm slices, 1.46 mm
/// pixels): the gate's ED (150 mL), where ten plain HC iterations fold 12
/// face pairs. Its points are interpolated with the arc-length
/// correspondence: with matched normals (the default) the
/// basal wedges that fold are gone from this frame, and the repair needs a
/// surface that has them.
inline const phantoms::PhantomSeries& crescent_series() {
  static const phantoms::PhantomSeries series = [] {
    phantoms::PhantomSpec spec;
    spec.family = "crescent-rv";
    spec.motion.frames = 10;
    return phantoms::generate_series(spec, phantoms::Subject{"s", 'F', 30, 1.6, 900, 150, 60});
  }();
  return series;
}

/// The true shape of crescent_cut's frame.
inline const phantoms::Shape& crescent_truth() {
  static const auto shape = crescent_series().truth.frame_shape(0);
  return *shape;
}

inline const TriangleMesh& crescent_cut() {
  static const TriangleMesh mesh = [] {
    const auto& series = crescent_series();
    recon::ReconParams p;
    p.points.correspondence = recon::CorrespondenceMethod::ArcLength;
    const auto sets = recon::frame_point_sets(series.contours, 0, p);
    return recon::graph_cut_surface(sets.at(0)).surface;
  }();
  return mesh;
}

}  // namespace rvbench::test_support
