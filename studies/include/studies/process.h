#pragma once
// Running another program: no shell, its own process group, a wall-clock
// timeout that kills the whole group, output to files.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace rvbench::studies {

struct ProcessParams {
  /// argv; argv[0] is looked up on PATH when it holds no '/'.
  std::vector<std::string> argv;
  std::filesystem::path working_dir;
  /// Set on top of this process's environment.
  std::map<std::string, std::string> env;
  double timeout_s = 60;
  /// Standard output and error are written to these files (truncated first).
  std::filesystem::path stdout_file, stderr_file;
};

struct ProcessResult {
  bool started = false;
  std::string start_error;  ///< Why the program could not be started.
  bool timed_out = false;   ///< Killed (with its process group) at the timeout.
  int exit_code = -1;       ///< When it exited by itself.
  int signal = 0;           ///< The signal that ended it, 0 if none.
  double wall_ms = 0;       ///< From start to end (or kill).
};

/// Starts argv in a new process group (posix_spawnp: no shell, so arguments
/// are passed as they are), waits for it at most timeout_s, and then sends
/// SIGKILL to the group. After a normal end the group is killed too, so
/// that nothing the program left in the background outlives it. Never
/// throws for the program's failures: they are in the result. Throws
/// InvalidInputError for an empty argv or a timeout not in (0, 86400] s.
ProcessResult run_process(const ProcessParams& params);

/// The last `max_bytes` bytes of a file ("" when absent), cut to whole
/// lines where possible.
std::string file_tail(const std::filesystem::path& file, std::size_t max_bytes = 4000);

}  // namespace rvbench::studies
