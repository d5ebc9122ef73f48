// libFuzzer target: the JSON contour reader. Any input must either parse into
// a validated ContourSet or raise InvalidInputError; any other exception, a
// crash or a sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "recon/contours/contour_io.h"
#include "rvbench/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto set = rvbench::recon::parse_contours_json(text, "fuzz.json");
    // A parsed set is valid: writing it and reading it back gives it again,
    // every field (the writer prints doubles to 17 digits, so the text of
    // the second writing equals the first's).
    const std::string written = rvbench::recon::contours_to_json(set);
    const auto again = rvbench::recon::parse_contours_json(written, "round-trip.json");
    if (rvbench::recon::contours_to_json(again) != written) __builtin_trap();
  } catch (const rvbench::InvalidInputError&) {
  }
  return 0;
}
