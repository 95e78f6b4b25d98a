#pragma once

// A folder of files for the running test, under the system's temporary folder.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>

namespace volscene {

/// A fresh, empty folder named after the running test's suite and name and the process, so
/// that tests run in parallel (ctest starts each in its own process, and checkouts side by
/// side run the same tests) never share one; removed when
/// destroyed, unless `keepOnFailure` and the test failed (its images stay to be looked at).
class TestDir {
 public:
  explicit TestDir(bool keepOnFailure = false) : keepOnFailure_(keepOnFailure) {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("volscene-") + test->test_suite_name() + "-" + test->name() +
                       "-" + std::to_string(getpid());
    std::replace(name.begin(), name.end(), '/', '-');  // parameterised names
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TestDir() {
    if (!(keepOnFailure_ && ::testing::Test::HasFailure())) {
      std::error_code ignored;
      std::filesystem::remove_all(path_, ignored);
    }
  }
  TestDir(const TestDir&) = delete;
  TestDir& operator=(const TestDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string string() const { return path_.string(); }
  template <class Name>
  std::filesystem::path operator/(const Name& name) const {
    return path_ / name;
  }

 private:
  bool keepOnFailure_;
  std::filesystem::path path_;
};

}  // namespace volscene
