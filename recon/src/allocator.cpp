#include "recon/allocator.h"

#include <cstdlib>  // defines __GLIBC__ with glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace rvbench::recon {

bool retain_freed_memory() {
#if defined(__GLIBC__)
  // Blocks up to 32 MiB (glibc's largest allowed threshold) come from the
  // heap, and free memory at its top is kept up to 1 GiB.
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024) == 1;
  return mmap_ok && trim_ok;
#else
  return false;
#endif
}

}  // namespace rvbench::recon
