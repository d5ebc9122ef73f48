#pragma once
// The runner's units of work and the inputs they share.
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>

#include "phantoms/phantom.h"
#include "rvbench/contours.h"
#include "studies/study.h"

namespace rvbench::studies {

/// One frame of one subject and variant (phantoms) or input: the cases of
/// all methods on it run together and are written as one file.
struct Unit {
  std::string subject, variant;
  int subject_index = 0, variant_index = 0;
  int input_index = -1;  ///< >= 0: a real input, else a phantom subject and variant.
  int frame = 0;
  /// subject/variant/frame (frame as three digits): unique and sortable.
  std::string key() const;
  /// The unit's case file name (the key with '_' for '/', .json).
  std::string file() const;
};

/// Loads each (subject, variant) series or input once, shared between threads.
class SeriesCache {
 public:
  /// Variants read back from a clinical format write it under
  /// work_dir/<subject>_<variant>/.
  SeriesCache(const Study& s, std::filesystem::path work_dir)
      : study_(s), work_dir_(std::move(work_dir)) {}
  struct Entry {
    ContourSet contours;
    std::optional<phantoms::Truth> truth;
    std::unique_ptr<phantoms::Shape> ed_shape;  ///< Of truth, parsed once for all its frames.
  };
  /// The entry of `u`. A thread that would wait for another thread's build
  /// first builds the entry of the first unit of `later` not yet cached (the
  /// next subject), so that no core idles while a series is generated.
  std::shared_ptr<const Entry> get(const Unit& u, std::span<const Unit> later = {});

 private:
  using Promise = std::promise<std::shared_ptr<const Entry>>;
  using Future = std::shared_future<std::shared_ptr<const Entry>>;
  std::pair<Future, std::shared_ptr<Promise>> claim(const Unit& u);
  void fulfil(Promise& promise, const Unit& u);
  std::shared_ptr<const Entry> build(const Unit& u) const;

  const Study& study_;
  std::filesystem::path work_dir_;
  std::mutex mutex_;
  std::map<std::string, Future> cache_;
};

}  // namespace rvbench::studies
