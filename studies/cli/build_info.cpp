// The version and git commit, compiled into this file only: a new commit
// (configure records it) recompiles this file and not every subcommand.
#include "commands.h"

namespace rvbench::cli {

const char* version() { return RVBENCH_VERSION; }
const char* git_commit() { return RVBENCH_GIT_COMMIT; }
nlohmann::json build_configuration() {
  return {{"compiler", RVBENCH_COMPILER},
          {"build_type", RVBENCH_BUILD_TYPE},
          {"sanitizers", RVBENCH_SANITIZERS}};
}

}  // namespace rvbench::cli
