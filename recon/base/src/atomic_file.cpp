#include "rvbench/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "rvbench/errors.h"

namespace rvbench {
namespace fs = std::filesystem;

namespace {
fs::path temporary_beside(const fs::path& path) {
  static std::atomic<unsigned long> counter{0};
  const auto tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
  // Keep the extension last: some writers choose the format by extension.
  // Appended piece by piece: g++ 12 -O3 warns (-Wrestrict, a false
  // positive) on "literal" + std::string&&.
  std::string name = ".";
  name += path.stem().string();
  name += ".tmp-";
  name += tag;
  name += path.extension().string();
  return path.parent_path() / name;
}

void ensure_parent(const fs::path& path) {
  const auto parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw IoError("cannot create folder '" + parent.string() + "': " + ec.message());
}

void fsync_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}
}  // namespace

void write_atomically_with(const fs::path& path,
                           const std::function<void(const fs::path&)>& writer) {
  ensure_parent(path);
  const fs::path tmp = temporary_beside(path);
  try {
    writer(tmp);
    if (!fs::exists(tmp)) throw IoError("writer produced no file for '" + path.string() + "'");
    fsync_file(tmp);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec)
      throw IoError("cannot rename '" + tmp.string() + "' to '" + path.string() +
                    "': " + ec.message());
  } catch (...) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    throw;
  }
}

void write_file_atomically(const fs::path& path, const std::string& content) {
  write_atomically_with(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out)
      throw IoError("cannot open '" + tmp.string() + "' for writing: " + std::strerror(errno));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) throw IoError("cannot write '" + path.string() + "'");
  });
}

std::string read_text_file(const fs::path& path) {
  // A folder or a device (/dev/zero) would read as empty or without end.
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec))
    throw IoError("'" + path.string() + "' is not a regular file");
  if (const auto size = fs::file_size(path, ec); !ec && size > kMaxTextFileBytes)
    throw InvalidInputError("'" + path.string() + "' is " + std::to_string(size >> 20) +
                            " MiB, more than any rvbench text input can be (1 GiB)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open '" + path.string() + "' for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rvbench
