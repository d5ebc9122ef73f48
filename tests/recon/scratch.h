#pragma once
// What the reader tests share: a fresh scratch folder per test, and the
// message of the InvalidInputError an expression raises.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "rvbench/errors.h"

namespace rvbench::test_support {

/// An empty folder named after `tag`, the process and the running test.
inline std::filesystem::path scratch_dir(const std::string& tag) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("rvbench-" + tag + "-" + std::to_string(::getpid()) + "-" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// What `f` throws as InvalidInputError, or "no error".
inline std::string invalid_input_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidInputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace rvbench::test_support
