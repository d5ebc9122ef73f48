#pragma once
// Where the tests find the repository, the shared data and the program.
// The paths are compiled into test_paths.cpp alone, so that the tests'
// other sources do not depend on where the checkout lies (a compiler cache
// then serves them across clones).
#include <string>

namespace rvbench::test_paths {

std::string source_dir();      ///< The repository's root.
std::string shared_data();     ///< ../shared/data beside the repository.
std::string rvbench_binary();  ///< build/rvbench of this build.

}  // namespace rvbench::test_paths
