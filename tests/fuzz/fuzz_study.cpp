// libFuzzer target: the study-file parser (format, cohort, phantom spec,
// acquisition, noise, methods and their reconstruction parameters). Any input
// must parse into a Study or raise InvalidInputError before any case runs.
// Shapes are not built (their volume integrals take a second each under the
// sanitizers); the phantom tests and the malformed corpus cover them.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "rvbench/errors.h"
#include "studies/study.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    return 0;
  }
  try {
    // Real-input paths are resolved against a folder that holds nothing.
    rvbench::studies::StudyParseOptions options;
    options.build_shapes = false;
    rvbench::studies::parse_study(j, "fuzz-study.json", "/nonexistent-fuzz-base", options);
  } catch (const rvbench::InvalidInputError&) {
  }
  return 0;
}
