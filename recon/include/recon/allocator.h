#pragma once
// Process-wide allocator tuning for programs that reconstruct many frames.

namespace rvbench::recon {

/// Keeps memory that a frame frees for the next frame instead of returning it
/// to the operating system. A frame allocates a few hundred MB in large
/// blocks (tetrahedra, facets, meshes) and frees them at its end; with
/// glibc's defaults those blocks are unmapped or trimmed and the next frame
/// touches fresh pages again, one page fault per 4 KiB: 6.5 % of a frame's
/// time in the per-frame benchmark, and 1.2 s of system time in the
/// paper-cohort study (156k faults, 45k with this). Sets glibc's mmap
/// threshold to its 32 MiB maximum and the trim threshold to 1 GiB. Call
/// once, before any threads start; results do not depend on it. Returns
/// false when the allocator is not glibc's or refused (nothing changed, or
/// part of it).
bool retain_freed_memory();

}  // namespace rvbench::recon
