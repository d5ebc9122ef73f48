#include "series_cache.h"

#include <algorithm>
#include <cstdio>

#include "recon/contours/contour_io.h"

namespace rvbench::studies {

std::string Unit::key() const {
  char f[16];
  std::snprintf(f, sizeof f, "%03d", frame);
  return subject + "/" + variant + "/" + f;
}

std::string Unit::file() const {
  std::string k = key();
  std::replace(k.begin(), k.end(), '/', '_');
  return k + ".json";
}

std::shared_ptr<const SeriesCache::Entry> SeriesCache::get(const Unit& u,
                                                           std::span<const Unit> later) {
  auto [fut, promise] = claim(u);
  if (promise) {  // this thread builds it; others wait on the future
    fulfil(*promise, u);
  } else if (fut.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
    for (const Unit& v : later) {
      auto [f2, p2] = claim(v);
      if (p2) {
        fulfil(*p2, v);
        break;
      }
    }
  }
  return fut.get();
}

// The entry's future, and a promise when this thread is the one to build it.
std::pair<SeriesCache::Future, std::shared_ptr<SeriesCache::Promise>> SeriesCache::claim(
    const Unit& u) {
  const std::string key = u.subject + "/" + u.variant;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = cache_.find(key);
  if (it != cache_.end()) return {it->second, nullptr};
  auto promise = std::make_shared<Promise>();
  Future fut = promise->get_future().share();
  cache_.emplace(key, fut);
  return {fut, promise};
}

void SeriesCache::fulfil(Promise& promise, const Unit& u) {
  try {
    promise.set_value(build(u));
  } catch (...) {
    promise.set_exception(std::current_exception());
  }
}

std::shared_ptr<const SeriesCache::Entry> SeriesCache::build(const Unit& u) const {
  auto e = std::make_shared<Entry>();
  if (u.input_index >= 0) {
    const auto i = static_cast<std::size_t>(u.input_index);
    e->contours = recon::read_contours(study_.inputs[i], study_.input_options[i]);
    return e;
  }
  const Variant& v = study_.variants[static_cast<std::size_t>(u.variant_index)];
  auto series = phantoms::generate_series(
      v.spec, study_.subjects[static_cast<std::size_t>(u.subject_index)], u.subject_index);
  if (v.input_format == PhantomFormat::Contours) {
    e->contours = std::move(series.contours);
  } else {
    const auto dir = work_dir_ / (u.subject + "_" + u.variant);
    const auto file = write_phantom_input(series, v.spec.acquisition, v.input_format, dir);
    e->contours =
        recon::read_contours(file, phantom_input_options(v.input_format, v.spec.acquisition, dir));
  }
  e->truth = std::move(series.truth);
  // Parsed once: the frames' shapes are transformed from it and share its
  // crease samples (computed by the first query, on the ED solid).
  if (study_.surface_frames != SurfaceFrames::None)
    e->ed_shape = phantoms::shape_from_json(e->truth->ed_shape);
  return e;
}

}  // namespace rvbench::studies
