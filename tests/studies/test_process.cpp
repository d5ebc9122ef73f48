// run_process (studies/process.h): arguments reach the program as they are
// (no shell), the working folder and environment are the ones asked for,
// and a timeout ends the whole process group.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "rvbench/errors.h"
#include "studies/process.h"

using namespace rvbench;
using namespace rvbench::studies;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rvbench_process_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(Process, ArgumentsWorkingFolderAndEnvironment) {
  const fs::path d = scratch("args");
  ProcessParams p;
  // A shell's metacharacters stay one argument: no shell is involved.
  p.argv = {"bash", "-c", "printf '%s|' \"$0\" \"$PWD\" \"$RVBENCH_TEST\"; echo oops >&2",
            "a b; $(rm -rf /)"};
  p.working_dir = d;
  p.env = {{"RVBENCH_TEST", "value with spaces"}};
  p.stdout_file = d / "out.txt";
  p.stderr_file = d / "err.txt";
  const ProcessResult r = run_process(p);
  ASSERT_TRUE(r.started) << r.start_error;
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(read(d / "out.txt"),
            "a b; $(rm -rf /)|" + fs::canonical(d).string() + "|value with spaces|");
  EXPECT_EQ(file_tail(d / "err.txt"), "oops\n");
}

TEST(Process, ExitStatusSignalAndMissingProgram) {
  const fs::path d = scratch("status");
  ProcessParams p;
  p.argv = {"bash", "-c", "exit 7"};
  EXPECT_EQ(run_process(p).exit_code, 7);
  p.argv = {"bash", "-c", "kill -ABRT $$"};
  const ProcessResult s = run_process(p);
  EXPECT_EQ(s.signal, SIGABRT);
  EXPECT_EQ(s.exit_code, -1);
  p.argv = {"/nonexistent/program"};
  const ProcessResult m = run_process(p);
  EXPECT_FALSE(m.started);
  EXPECT_NE(m.start_error.find("No such file"), std::string::npos) << m.start_error;
  p.argv = {};
  EXPECT_THROW(run_process(p), InvalidInputError);
  p.argv = {"true"};
  p.timeout_s = 0;
  EXPECT_THROW(run_process(p), InvalidInputError);
}

TEST(Process, ATimeoutKillsTheWholeGroup) {
  // The program starts a child that would write a file after 3 s, then
  // waits. Killed at 0.5 s with its group, the child never writes.
  const fs::path d = scratch("timeout");
  ProcessParams p;
  p.argv = {"bash", "-c", "(sleep 3; touch late) & wait"};
  p.working_dir = d;
  p.timeout_s = 0.5;
  const ProcessResult r = run_process(p);
  EXPECT_TRUE(r.timed_out);
  EXPECT_GE(r.wall_ms, 500);
  EXPECT_LT(r.wall_ms, 5000);
  ::sleep(4);
  EXPECT_FALSE(fs::exists(d / "late"));
}

TEST(Process, FileTailKeepsWholeLines) {
  const fs::path d = scratch("tail");
  {
    std::ofstream out(d / "log.txt");
    for (int i = 0; i < 1000; ++i) out << "line " << i << "\n";
  }
  const std::string t = file_tail(d / "log.txt", 50);
  EXPECT_LE(t.size(), 50u);
  EXPECT_EQ(t.substr(0, 5), "line ");
  EXPECT_EQ(t.substr(t.size() - 9), "line 999\n");
  EXPECT_EQ(file_tail(d / "absent.txt"), "");
}
