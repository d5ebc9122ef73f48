// Atomic writes: a reader sees the old file or the whole new one, never a
// part, also when the writing process is killed (SIGKILL) mid-write.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "rvbench/atomic_file.h"
#include "rvbench/errors.h"

namespace {
using namespace rvbench;
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("rvbench-atomic-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::size_t visible_files(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    n += e.path().filename().string().rfind('.', 0) != 0;
  return n;
}

TEST(AtomicFile, WritesAndReplacesWholeFiles) {
  const fs::path d = fresh_dir("replace");
  write_file_atomically(d / "sub" / "a.txt", "first");
  EXPECT_EQ(read_text_file(d / "sub" / "a.txt"), "first");
  write_file_atomically(d / "sub" / "a.txt", "second, longer");
  EXPECT_EQ(read_text_file(d / "sub" / "a.txt"), "second, longer");
  // No temporary is left behind.
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d / "sub")) ++entries;
  EXPECT_EQ(entries, 1u);
}

TEST(AtomicFile, FailingWriterLeavesTheOldFileAndNoTemporary) {
  const fs::path d = fresh_dir("fail");
  write_file_atomically(d / "r.csv", "old,complete\n");
  EXPECT_THROW(write_atomically_with(d / "r.csv",
                                     [](const fs::path& tmp) {
                                       std::ofstream(tmp) << "half";
                                       throw IoError("disk full (simulated)");
                                     }),
               IoError);
  EXPECT_EQ(read_text_file(d / "r.csv"), "old,complete\n");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  EXPECT_EQ(entries, 1u);
  // A writer that produces nothing is an error too, and leaves the old file.
  EXPECT_THROW(write_atomically_with(d / "r.csv", [](const fs::path&) {}), IoError);
  EXPECT_EQ(read_text_file(d / "r.csv"), "old,complete\n");
}

TEST(AtomicFile, KilledWriterNeverLeavesAPartialFile) {
  const fs::path d = fresh_dir("kill");
  const fs::path target = d / "result.json";
  write_file_atomically(target, "{\"old\": true}\n");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Writes 1 MiB, then stalls before finishing: the parent kills it there.
    write_atomically_with(target, [](const fs::path& tmp) {
      std::ofstream out(tmp, std::ios::binary);
      out << std::string(1 << 20, 'x') << std::flush;
      std::this_thread::sleep_for(std::chrono::seconds(60));
      out << "end";
    });
    ::_exit(0);
  }
  // Wait until the child's temporary exists and holds the first MiB.
  bool started = false;
  for (int k = 0; k < 400 && !started; ++k) {
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().filename().string().rfind(".result.tmp-", 0) == 0 &&
          fs::file_size(e.path()) >= (1u << 20))
        started = true;
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ASSERT_TRUE(started) << "the child never started writing";
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  // The result is the old one, whole; only the hidden temporary remains.
  EXPECT_EQ(read_text_file(target), "{\"old\": true}\n");
  EXPECT_EQ(visible_files(d), 1u);
}

TEST(AtomicFile, ReadRejectsFoldersAndDevices) {
  const fs::path d = fresh_dir("read");
  EXPECT_THROW(read_text_file(d), IoError);
  EXPECT_THROW(read_text_file("/dev/zero"), IoError);
  EXPECT_THROW(read_text_file(d / "missing.txt"), IoError);
}

}  // namespace
