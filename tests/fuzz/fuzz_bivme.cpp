// libFuzzer target: the biv-me guide-point reader (SliceInfoFile.txt and
// GPFile_NNN.txt). The input is split at the first form feed (\f): before it
// the SliceInfoFile text, after it one GPFile per further \f. Any input must
// parse or raise InvalidInputError.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "recon/contours/contour_io.h"
#include "rvbench/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t k = 0; k <= all.size(); ++k)
    if (k == all.size() || all[k] == '\f') {
      parts.push_back(all.substr(start, k - start));
      start = k + 1;
    }
  std::vector<rvbench::recon::BivmeFrameText> frames;
  for (std::size_t k = 1; k < parts.size(); ++k)
    frames.push_back(
        {static_cast<int>(k - 1), "GPFile_" + std::to_string(k - 1) + ".txt", parts[k]});
  try {
    // A folder that parses is a valid contour set: its JSON reads back to
    // the same text.
    const auto set =
        rvbench::recon::parse_bivme(parts[0], "SliceInfoFile.txt", frames, "fuzz-folder");
    const std::string written = rvbench::recon::contours_to_json(set);
    const auto again = rvbench::recon::parse_contours_json(written, "round-trip.json");
    if (rvbench::recon::contours_to_json(again) != written) __builtin_trap();
  } catch (const rvbench::InvalidInputError&) {
  }
  return 0;
}
