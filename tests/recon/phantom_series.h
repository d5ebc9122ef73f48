#pragma once
// The phantom series the recon tests share: a family at the acquisition
// defaults (8 mm slices, 1.46 mm pixels, exact contours) for the subject of
// issue 3's acceptance tests, whose shapes keep their own size (no target
// volumes).
#include "phantoms/phantom.h"

namespace rvbench::test_support {

/// `spec` as given (family, frames, shape parameters), for that subject.
inline phantoms::PhantomSeries exact_series(const phantoms::PhantomSpec& spec) {
  return phantoms::generate_series(spec, phantoms::Subject{"s", 'F', 30, 1.6, 900, 0, 0});
}

/// `frames` frames of `family` with its default shape.
inline phantoms::PhantomSeries exact_series(const char* family, int frames = 1) {
  phantoms::PhantomSpec spec;
  spec.family = family;
  spec.motion.frames = frames;
  return exact_series(spec);
}

/// A case of the phantom-accuracy study: one subject of 150 / 60 mL, 10
/// frames, exact contours at the given slice spacing.
inline phantoms::PhantomSeries accuracy_case(const char* family, double slice_mm) {
  phantoms::PhantomSpec spec;
  spec.family = family;
  spec.motion.frames = 10;
  spec.acquisition.slice_thickness_mm = slice_mm;
  return phantoms::generate_series(spec, phantoms::Subject{"phantom", 'F', 30, 1.6, 900, 150, 60});
}

}  // namespace rvbench::test_support
