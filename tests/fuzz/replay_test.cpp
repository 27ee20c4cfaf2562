// SPDX-License-Identifier: BSD-3-Clause
// Replays every kept fuzz input (seeds, reproducers of fixed findings, and for the loader the
// bundled scenario files) through the fuzzers' property checks, in any build: one test per file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "flinq/scenarios/scenario.hpp"
#include "fuzz_targets.hpp"

namespace flinq::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> FilesIn(const std::vector<std::string>& folders) {
  std::vector<std::string> files;
  for (const std::string& folder : folders) {
    const fs::path path = fs::path(FLINQ_SOURCE_DIR) / folder;
    if (!fs::is_directory(path)) continue;
    for (const fs::directory_entry& entry : fs::directory_iterator(path)) {
      // README.md documents a folder; it is no input.
      if (entry.is_regular_file() && entry.path().filename() != "README.md") {
        files.push_back(fs::relative(entry.path(), FLINQ_SOURCE_DIR).string());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::string> LoaderInputs() {
  return FilesIn(
      {"scenarios", "fuzz/seeds/scenario_loader", "fuzz/corpus-regressions/scenario_loader"});
}
std::vector<std::string> GameInputs() {
  return FilesIn({"fuzz/seeds/random_game", "fuzz/corpus-regressions/random_game"});
}

std::string ReadBytes(const std::string& relative_path) {
  std::ifstream file(fs::path(FLINQ_SOURCE_DIR) / relative_path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

const std::uint8_t* Bytes(const std::string& text) {
  return reinterpret_cast<const std::uint8_t*>(text.data());
}

// A test name from a path: letters, digits and underscores only.
std::string TestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

class ScenarioLoaderReplay : public ::testing::TestWithParam<std::string> {};
class RandomGameReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(ScenarioLoaderReplay, LoadsOrRejectsCleanly) {
  const std::string text = ReadBytes(GetParam());
  EXPECT_EQ(CheckScenarioLoader(Bytes(text), text.size()), "") << GetParam();
}

TEST_P(RandomGameReplay, SolvesWithoutFailure) {
  const std::string bytes = ReadBytes(GetParam());
  EXPECT_EQ(CheckRandomGame(Bytes(bytes), bytes.size()), "") << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Inputs, ScenarioLoaderReplay, ::testing::ValuesIn(LoaderInputs()),
                         TestName);
INSTANTIATE_TEST_SUITE_P(Inputs, RandomGameReplay, ::testing::ValuesIn(GameInputs()), TestName);

// Guards against a moved folder silently leaving nothing to replay.
TEST(FuzzReplay, FindsTheKeptInputs) {
  EXPECT_GE(LoaderInputs().size(), 5u);
  EXPECT_GE(GameInputs().size(), 3u);
}

// Found while writing the loader's seeds: a horizon of INT_MAX loaded, and the solver's
// K + 1 columns overflowed int; a huge dt made t_k = k·dt infinite.
TEST(FuzzReplay, LoaderRejectsTimeGridsTheSolversCannotHold) {
  const auto scenario = [](const std::string& grid) {
    return "{\"name\": \"g\", " + grid +
           ", \"players\": [{\"name\": \"a\", \"model\": \"Unicycle4D\", "
           "\"initial_state\": {\"v\": 1}, \"costs\": []}]}";
  };
  EXPECT_NO_THROW(ParseScenario(scenario("\"dt\": 0.1, \"horizon\": 10000"), "ok"));
  try {
    ParseScenario(scenario("\"dt\": 0.1, \"horizon\": 2147483647"), "long");
    ADD_FAILURE() << "a horizon of 2147483647 steps loaded";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("horizon: must be at most 10000"), std::string::npos)
        << e.what();
  }
  try {
    ParseScenario(scenario("\"dt\": 1e305, \"horizon\": 10000"), "huge_dt");
    ADD_FAILURE() << "dt = 1e305 with 10000 steps loaded";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("dt: horizon * dt must be finite"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace flinq::fuzz
