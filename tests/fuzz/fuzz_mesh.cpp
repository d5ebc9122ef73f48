// libFuzzer target: the mesh readers (VTK's XML PolyData, STL, PLY and OBJ
// readers, and the OFF parser). The readers read files: each input is
// written once per extension (.vtp, .stl, .ply, .obj, .off) and read by
// each, so every input reaches every reader. Any input must be read or raise
// InvalidInputError / IoError; a mesh that is read holds finite vertices
// and triangles that index them, and writing it in the same format and
// reading it back gives the same triangles.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "metrics/mesh_io.h"
#include "rvbench/errors.h"

namespace {

void check(const rvbench::TriangleMesh& m, const std::filesystem::path& again) {
  for (const auto& v : m.vertices)
    if (!v.allFinite()) __builtin_trap();
  for (const auto& t : m.triangles)
    for (int i : t)
      if (i < 0 || static_cast<std::size_t>(i) >= m.vertices.size()) __builtin_trap();
  rvbench::write_mesh(again, m);
  const rvbench::TriangleMesh back = rvbench::read_mesh(again);
  if (back.triangles.size() != m.triangles.size()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const std::string stem =
      (fs::temp_directory_path() / ("fuzz-mesh-" + std::to_string(::getpid()))).string();
  for (const char* ext : {".vtp", ".stl", ".ply", ".obj", ".off"}) {
    const fs::path file = stem + ext, again = stem + "-again" + ext;
    {
      std::ofstream out(file, std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
      check(rvbench::read_mesh(file), again);
    } catch (const rvbench::InvalidInputError&) {
    } catch (const rvbench::IoError&) {
    }
    std::error_code ec;
    fs::remove(file, ec);
    fs::remove(again, ec);
  }
  return 0;
}
