#include "studies/process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <thread>

#include "rvbench/errors.h"

extern char** environ;

namespace rvbench::studies {
namespace fs = std::filesystem;

namespace {

// posix_spawn's attributes and file actions, released on every path.
struct SpawnSetup {
  posix_spawnattr_t attr{};
  posix_spawn_file_actions_t actions{};
  SpawnSetup() {
    posix_spawnattr_init(&attr);
    posix_spawn_file_actions_init(&actions);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;
};

}  // namespace

ProcessResult run_process(const ProcessParams& p) {
  if (p.argv.empty() || p.argv[0].empty()) throw InvalidInputError("run_process: empty command");
  if (!std::isfinite(p.timeout_s) || !(p.timeout_s > 0 && p.timeout_s <= 86400))
    throw InvalidInputError("run_process: timeout must lie in (0, 86400] s");
  ProcessResult r;
  // The environment: ours, with the overrides replacing or adding names.
  std::vector<std::string> env_strings;
  for (char** e = environ; e && *e; ++e) {
    const std::string s = *e;
    const auto eq = s.find('=');
    if (eq != std::string::npos && p.env.count(s.substr(0, eq))) continue;
    env_strings.push_back(s);
  }
  for (const auto& [k, v] : p.env) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp, argv;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> args = p.argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  SpawnSetup setup;
  posix_spawnattr_setflags(&setup.attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&setup.attr, 0);  // its own group, led by itself
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setsigmask(&setup.attr, &none);
  posix_spawnattr_setsigdefault(&setup.attr, &all);
  if (!p.working_dir.empty())
    posix_spawn_file_actions_addchdir_np(&setup.actions, p.working_dir.c_str());
  posix_spawn_file_actions_addopen(&setup.actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  const std::string out =
      p.stdout_file.empty() ? "/dev/null" : fs::absolute(p.stdout_file).string();
  const std::string err =
      p.stderr_file.empty() ? "/dev/null" : fs::absolute(p.stderr_file).string();
  posix_spawn_file_actions_addopen(&setup.actions, STDOUT_FILENO, out.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&setup.actions, STDERR_FILENO, err.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &setup.actions, &setup.attr, argv.data(), envp.data());
  if (rc != 0) {
    r.start_error = "cannot start '" + p.argv[0] + "': " + std::strerror(rc);
    return r;
  }
  r.started = true;
  const auto deadline = t0 + std::chrono::duration<double>(p.timeout_s);
  int status = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) break;
    if (Clock::now() >= deadline) {
      r.timed_out = true;
      ::kill(-pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  ::kill(-pid, SIGKILL);  // whatever it left behind in its group
  if (!r.timed_out) {
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  } else {
    r.signal = SIGKILL;
  }
  return r;
}

std::string file_tail(const fs::path& file, std::size_t max_bytes) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) return "";
  const auto size = static_cast<std::size_t>(in.tellg());
  const std::size_t n = std::min(size, max_bytes);
  in.seekg(static_cast<std::streamoff>(size - n));
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  if (n < size) {  // cut to the first whole line
    const auto nl = s.find('\n');
    if (nl != std::string::npos && nl + 1 < s.size()) s = s.substr(nl + 1);
  }
  return s;
}

}  // namespace rvbench::studies
