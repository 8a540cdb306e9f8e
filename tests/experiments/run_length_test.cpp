// iterations_run: the iterations a training run took, from its summary.json, against files
// written by hand.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "geomloss/experiments/run_length.h"
#include "geomloss/sfm/errors.h"

namespace geomloss::experiments {
namespace {

namespace fs = std::filesystem;

fs::path run_with(const std::string& summary) {
  static int n = 0;
  const fs::path dir = fs::temp_directory_path() / ("geomloss_run_length_" + std::to_string(::getpid()) + "_" + std::to_string(++n));
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << summary;
  return dir;
}

std::string error_of(const fs::path& dir) {
  try {
    iterations_run(dir);
  } catch (const sfm::FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(experiments_run_length, SumsTheStagesIterations) {
  // A stage stopped early by --until-converged records the iterations it ran, not its cap.
  EXPECT_EQ(iterations_run(run_with(R"({"stages": [{"loss": "reprojection", "iterations": 4370, "status": "finished"}]})")), 4370);
  EXPECT_EQ(iterations_run(run_with(R"({"stages": [{"iterations": 600}, {"iterations": 150}]})")), 750);
}

TEST(experiments_run_length, BadSummariesNameTheFileAndTheField) {
  const fs::path missing = fs::temp_directory_path() / "geomloss_run_length_nothing_here";
  EXPECT_NE(error_of(missing).find("geomloss_run_length_nothing_here/summary.json"), std::string::npos);
  EXPECT_NE(error_of(run_with("{not json")).find("expected a JSON object"), std::string::npos);
  EXPECT_NE(error_of(run_with(R"({"stages": []})")).find("expected a non-empty array 'stages'"), std::string::npos);
  EXPECT_NE(error_of(run_with(R"({"stages": [{"iterations": 5}, {"iterations": -1}]})")).find("stages[1].iterations"),
            std::string::npos);
  EXPECT_NE(error_of(run_with(R"({"stages": [{"iterations": 2.5}]})")).find("stages[0].iterations: expected a non-negative integer"),
            std::string::npos);
}

}  // namespace
}  // namespace geomloss::experiments
