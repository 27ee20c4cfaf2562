// SPDX-License-Identifier: BSD-3-Clause
// Helpers of the report's tests: the fixtures, scratch copies of them, and reading the page.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace flinq::report_testing {

namespace fs = std::filesystem;
using Json = nlohmann::json;

inline const fs::path kFixtures = fs::path(FLINQ_SOURCE_DIR) / "tests" / "report" / "fixtures";
inline const std::string kToy = (kFixtures / "toy").string();
inline const std::string kSolo = (kFixtures / "toy_baseline_only").string();
inline const std::string kMonteCarlo = (kFixtures / "toy_monte_carlo").string();
/// Result files of `flinq solve -o` for the toy game, one per solver.
inline const std::string kSolveFlat = (kFixtures / "toy_solve" / "flat.json").string();
inline const std::string kSolveBaseline = (kFixtures / "toy_solve" / "baseline.json").string();

inline std::string ReadFile(const fs::path& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

inline void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

inline int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

inline bool Contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

/// The page's <script type="application/json" id="flinq-data"> content, parsed.
inline Json EmbeddedData(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"flinq-data\">";
  const std::size_t begin = html.find(open);
  EXPECT_NE(begin, std::string::npos);
  if (begin == std::string::npos) return {};
  const std::size_t start = begin + open.size();
  const std::size_t end = html.find("</script>", start);
  EXPECT_NE(end, std::string::npos);
  return Json::parse(html.substr(start, end - start));
}

/// A scratch copy of a fixture directory, removed afterwards.
class FixtureCopy {
 public:
  explicit FixtureCopy(const std::string& fixture) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() / ("flinq_report_test_" + std::string(info->name()) + "_" +
                                         std::to_string(reinterpret_cast<std::uintptr_t>(this)));
    fs::remove_all(root_);
    dir_ = root_ / fs::path(fixture).filename();
    fs::create_directories(root_);
    fs::copy(fixture, dir_, fs::copy_options::recursive);
  }
  ~FixtureCopy() {
    std::error_code error;
    fs::remove_all(root_, error);
  }
  std::string dir() const { return dir_.string(); }
  fs::path file(const std::string& name) const { return dir_ / name; }
  fs::path root() const { return root_; }
  /// Replaces the first `from` by `to` in one of the files.
  void Edit(const std::string& name, const std::string& from, const std::string& to) const {
    std::string text = ReadFile(file(name));
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << "'" << from << "' is not in " << name;
    text.replace(at, from.size(), to);
    WriteFile(file(name), text);
  }

 private:
  fs::path root_, dir_;
};

}  // namespace flinq::report_testing
