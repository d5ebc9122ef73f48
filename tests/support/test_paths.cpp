#include "test_paths.h"

namespace rvbench::test_paths {

std::string source_dir() { return RVBENCH_SOURCE_DIR; }
std::string shared_data() { return RVBENCH_SHARED_DATA; }
std::string rvbench_binary() { return RVBENCH_BINARY; }

}  // namespace rvbench::test_paths
