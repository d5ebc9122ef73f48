#include "rvbench/format_kind.h"

#include <utility>

#include "rvbench/errors.h"

namespace rvbench {

void require_format_kind(const nlohmann::json& j, const std::string& expected,
                         const std::string& where) {
  static const std::pair<const char*, const char*> kinds[] = {
      {"rvbench-contours", "a contour file"},
      {"rvbench-truth", "a phantom truth file"},
      {"rvbench-study", "a study file"},
      {"rvbench-gate-baseline", "a gate baseline"}};
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string()) return;
  const std::string format = j["format"].get<std::string>();
  if (format == expected) return;
  std::string want = "the file expected", have;
  for (const auto& [f, k] : kinds) {
    if (expected == f) want = k;
    if (format == f) have = k;
  }
  if (!have.empty())
    throw InvalidInputError(where + " is " + have + " (format \"" + format + "\"), not " + want);
}

}  // namespace rvbench
