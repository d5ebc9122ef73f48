#pragma once
// Atomic file output: a killed run never leaves a half-written result.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace rvbench {

/// Writes `content` to `path` atomically: to a temporary file in the same
/// folder, flushed, then renamed over `path`. Creates missing parent folders.
/// Throws IoError naming the path on failure; an existing `path` is untouched then.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

/// Runs `writer(temporary_path)` and renames the temporary file onto `path`
/// when it returns normally; removes the temporary on failure (and rethrows).
/// For writers that insist on a file name (VTK, CGAL).
void write_atomically_with(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path&)>& writer);

/// Reads a whole text file. Throws IoError naming the path (also for a
/// folder or a device), InvalidInputError for a file over kMaxTextFileBytes.
std::string read_text_file(const std::filesystem::path& path);

/// Largest file read_text_file accepts (bytes).
inline constexpr std::uintmax_t kMaxTextFileBytes = std::uintmax_t{1} << 30;

}  // namespace rvbench
